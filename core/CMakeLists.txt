trackgrasp_module(core)
