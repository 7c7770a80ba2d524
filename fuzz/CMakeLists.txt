# libFuzzer targets (only with -DTRACKGRASP_FUZZ=ON, clang): each feeds arbitrary bytes to one
# reader of untrusted input and must never crash, leak, hang or trip a sanitizer; bad input
# may only end in core::Error. Seeds: corpus/<target>/; inputs that once failed:
# regressions/<target>/ (each also has a GoogleTest in tests/<module>/). scripts/sanitize.sh
# builds and runs them. docs/reliability.md has the details and the measured runs.
function(trackgrasp_fuzz_target name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  trackgrasp_warnings(${name})
endfunction()

trackgrasp_fuzz_target(fuzz_scenario trackgrasp::sim trackgrasp::render trackgrasp::control
                       trackgrasp::world trackgrasp::core)
trackgrasp_fuzz_target(fuzz_rig trackgrasp::core)
trackgrasp_fuzz_target(fuzz_measurement_csv trackgrasp::tracking trackgrasp::core)
trackgrasp_fuzz_target(fuzz_packet trackgrasp::control trackgrasp::core)
