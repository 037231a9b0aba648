# HIL on vcan: `superball hil run` (the virtual robot + six strut-fw processes) driven as a
# subprocess, its JSON summary and candump log checked. Each ctest entry boots the vcan sandbox
# once and runs one group of cases (see test_hil.cpp for the wall time of each).
add_executable(test_hil test_hil.cpp)
superball_defaults(test_hil)
target_link_libraries(test_hil PRIVATE sb_firmware nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(test_hil PRIVATE SB_SUPERBALL="$<TARGET_FILE:superball_cli>")
add_dependencies(test_hil superball_cli)
if(TARGET sb_protocol_tools)
  # The DBC-based candump decoder: the log is checked as other DBC tools would read it.
  target_link_libraries(test_hil PRIVATE sb_protocol_tools)
  target_compile_definitions(test_hil PRIVATE SB_HAVE_CANDUMP_DECODER=1)
endif()

superball_vcan_test(vcan.hil.nominal test_hil --gtest_filter=HilNominal.*)
superball_vcan_test(vcan.hil.kill_restart test_hil --gtest_filter=HilKill.*)
superball_vcan_test(vcan.hil.drop test_hil --gtest_filter=HilDrop.*)
superball_vcan_test(vcan.hil.storm test_hil --gtest_filter=HilStorm.*)
# Boards 0 and 3 as the arm64 / armhf board images under qemu-user; skipped (ctest says so)
# unless SUPERBALL_STRUT_FW_ARM64/_ARMHF name them, as tools/superball test does after the cross
# builds.
superball_vcan_test(vcan.hil.emulated test_hil --gtest_filter=HilEmulated.*)
if(TEST vcan.hil.emulated)
  set_tests_properties(vcan.hil.emulated PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
endif()
# The same runs timed: missed deadlines depend on the machine's load, so they are perf entries
# (label perf, left out by `tools/superball test`; run with `ctest -L perf`).
superball_vcan_perf_test(perf.hil.nominal test_hil --gtest_filter=HilDeadlines.Nominal*)
superball_vcan_perf_test(perf.hil.drop test_hil --gtest_filter=HilDeadlines.Drop*)
superball_vcan_perf_test(perf.hil.emulated test_hil --gtest_filter=HilEmulatedDeadlines.*)
if(TEST perf.hil.emulated)
  set_tests_properties(perf.hil.emulated PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
endif()

# The server's figures against a fake port: no bus, no sandbox.
superball_test(test_robot_server_figures test_robot_server_figures.cpp)
target_link_libraries(test_robot_server_figures PRIVATE sb_hil)

# HIL with CiA 402 drives: six drive buses beside the robot bus in the sandbox.
add_executable(test_hil_cia402 test_hil_cia402.cpp)
superball_defaults(test_hil_cia402)
target_link_libraries(test_hil_cia402 PRIVATE sb_firmware nlohmann_json::nlohmann_json
                                              GTest::gtest_main)
target_compile_definitions(test_hil_cia402 PRIVATE SB_SUPERBALL="$<TARGET_FILE:superball_cli>")
add_dependencies(test_hil_cia402 superball_cli)
if(TARGET sb_protocol_tools)
  target_link_libraries(test_hil_cia402 PRIVATE sb_protocol_tools)
  target_compile_definitions(test_hil_cia402 PRIVATE SB_HAVE_CANDUMP_DECODER=1)
endif()
superball_drive_bus_vcan_test(vcan.hil.cia402 test_hil_cia402 --gtest_filter=HilCia402.*)
superball_drive_bus_vcan_perf_test(perf.hil.cia402 test_hil_cia402
                                   --gtest_filter=HilCia402Timing.*)
superball_drive_bus_vcan_test(vcan.hil.cia402_faults test_hil_cia402
                              --gtest_filter=HilCia402Faults.*:HilCia402SdoAbort.*)
superball_drive_bus_vcan_test(vcan.hil.cia402_estop test_hil_cia402 --gtest_filter=HilCia402Estop.*)
superball_drive_bus_vcan_test(vcan.hil.cia402_kill test_hil_cia402 --gtest_filter=HilCia402Kill.*)
