# tracking: the trajectory generator's α-β-γ is tracking's `abg` filter. Threads: its
# threaded mode.
trackgrasp_module(control DEPS trackgrasp::core trackgrasp::tracking Threads::Threads)
