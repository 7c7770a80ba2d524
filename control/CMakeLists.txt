# Threads: the trajectory generator's threaded mode. (Its α-β-γ is core's, shared with
# tracking's `abg`: control does not link tracking, DESIGN §2.)
trackgrasp_module(control DEPS trackgrasp::core Threads::Threads)
