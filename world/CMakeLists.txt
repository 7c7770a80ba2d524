trackgrasp_module(world DEPS trackgrasp::core PRIVATE_DEPS yaml-cpp)
