trackgrasp_module(control DEPS trackgrasp::core)
