trackgrasp_module(tracking DEPS trackgrasp::core)
