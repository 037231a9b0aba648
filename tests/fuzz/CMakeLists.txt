# The `fuzz` preset (clang++-14, SUPERBALL_FUZZ=ON, -fsanitize=address,undefined, every target
# also built with -fsanitize=fuzzer-no-link for coverage): the libFuzzer targets of tests/fuzz,
# each a ctest entry `fuzz.<target>` (label fuzz) that runs SUPERBALL_FUZZ_SECONDS from its
# committed corpus (corpus/<target>/), and the unit and lockstep test binaries under the
# sanitizers, one ctest entry `sanitized.<binary>` each (label sanitized). `tools/superball test`
# builds the targets superball-fuzzers and superball-sanitized-tests and runs both labels.
# A long run by hand (figures in docs/RESULTS.md):
#   build/fuzz/tests/fuzz/fuzz_strut_node -max_total_time=600 -seed=7 SCRATCH tests/fuzz/corpus/fuzz_strut_node
set(SUPERBALL_FUZZ_SECONDS 10 CACHE STRING "Seconds each fuzz.* ctest entry fuzzes")

add_custom_target(superball-fuzzers)
add_custom_target(superball-sanitized-tests)

function(superball_fuzzer name)
  add_executable(${name} ${name}.cpp)
  superball_defaults(${name})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE ${ARGN})
  add_dependencies(superball-fuzzers ${name})
  add_test(NAME fuzz.${name}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.sh $<TARGET_FILE:${name}>
                   ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name} ${SUPERBALL_FUZZ_SECONDS}
                   ${CMAKE_CURRENT_BINARY_DIR}/artifacts/${name})
  math(EXPR _timeout "${SUPERBALL_FUZZ_SECONDS} * 3 + 60")
  set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT ${_timeout})
endfunction()

superball_fuzzer(fuzz_frame_codec sb_firmware)
superball_fuzzer(fuzz_strut_node sb_firmware sb_can_drives)
superball_fuzzer(fuzz_estop_boards sb_firmware)
superball_fuzzer(fuzz_command_server sb_firmware)
superball_fuzzer(fuzz_cia402_bank sb_firmware sb_can_drives sb_canopen_sim)
superball_fuzzer(fuzz_config_file sb_fw_config_file)
superball_fuzzer(fuzz_store_records sb_firmware)
superball_fuzzer(fuzz_store_marker sb_hal_linux)
superball_fuzzer(fuzz_pool_file sb_policies_io)
superball_fuzzer(fuzz_candump sb_protocol_tools)
target_compile_definitions(fuzz_candump PRIVATE SB_DBC_FILE="${PROJECT_SOURCE_DIR}/docs/superball.dbc")

# The unit and lockstep tests (tests/unit, tests/lockstep) of this build, under ASan and UBSan:
# found by their sources, so a new test binary there is covered without an edit here.
get_property(_test_targets DIRECTORY ${PROJECT_SOURCE_DIR}/tests PROPERTY BUILDSYSTEM_TARGETS)
foreach(_t IN LISTS _test_targets)
  get_target_property(_type ${_t} TYPE)
  get_target_property(_sources ${_t} SOURCES)
  if(_type STREQUAL "EXECUTABLE" AND _sources MATCHES "(^|;|/)(unit|lockstep)/test_[^;]*\\.cpp")
    add_dependencies(superball-sanitized-tests ${_t})
    add_test(NAME sanitized.${_t} COMMAND ${_t} WORKING_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
    set_tests_properties(sanitized.${_t} PROPERTIES LABELS sanitized TIMEOUT 900)
  endif()
endforeach()
