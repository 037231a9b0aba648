include(GoogleTest)

# In a cross build the tests run under CMAKE_CROSSCOMPILING_EMULATOR (qemu-user).
function(superball_test name)
  add_executable(${name} ${ARGN})
  superball_defaults(${name})
  target_link_libraries(${name} PRIVATE GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30)
endfunction()

superball_test(test_topology unit/test_topology.cpp)
target_link_libraries(test_topology PRIVATE sb_topology)

# Strut firmware: protocol, state estimation, flop edge, pooling agents, safety, StrutNode.
superball_test(test_protocol unit/test_protocol.cpp)
target_link_libraries(test_protocol PRIVATE sb_firmware)
superball_test(test_face_estimation unit/test_face_estimation.cpp)
target_link_libraries(test_face_estimation PRIVATE sb_firmware)
superball_test(test_flop_edge unit/test_flop_edge.cpp)
target_link_libraries(test_flop_edge PRIVATE sb_firmware)
superball_test(test_pool_agents unit/test_pool_agents.cpp)
target_link_libraries(test_pool_agents PRIVATE sb_firmware)
superball_test(test_recovery unit/test_recovery.cpp)
target_link_libraries(test_recovery PRIVATE sb_firmware)
superball_test(test_strut_node_recovery unit/test_strut_node_recovery.cpp)
target_link_libraries(test_strut_node_recovery PRIVATE sb_firmware)
superball_test(test_safety unit/test_safety.cpp)
target_link_libraries(test_safety PRIVATE sb_firmware)
superball_test(test_safety_record unit/test_safety_record.cpp)
target_link_libraries(test_safety_record PRIVATE sb_firmware)
# The drive bus's CANopen / CiA 402 numbers against the specs' tables, written out literally.
superball_test(test_canopen_tables unit/test_canopen_tables.cpp)
target_link_libraries(test_canopen_tables PRIVATE sb_firmware)
superball_test(test_strut_node unit/test_strut_node.cpp)
target_link_libraries(test_strut_node PRIVATE sb_firmware)
superball_test(test_strut_node_estop unit/test_strut_node_estop.cpp)
target_link_libraries(test_strut_node_estop PRIVATE sb_firmware)
# Signed pools on the fake verifier: what a board writes and what it runs at boot.
superball_test(test_pool_trust unit/test_pool_trust.cpp)
target_link_libraries(test_pool_trust PRIVATE sb_firmware)
# Own binary: it replaces the global operator new/delete to count heap use.
superball_test(test_strut_node_alloc unit/test_strut_node_alloc.cpp)
target_link_libraries(test_strut_node_alloc PRIVATE sb_firmware)
# What differs on a 32-bit board (armhf) or at long uptimes: no microsecond counter truncated at
# 2^32, and the bytes of every frame and store record as documented (run under qemu-user too).
superball_test(test_time_wrap unit/test_time_wrap.cpp)
target_link_libraries(test_time_wrap PRIVATE sb_can_drives)
superball_test(test_wire_layout unit/test_wire_layout.cpp)
target_link_libraries(test_wire_layout PRIVATE sb_firmware)
# Flop odometry (firmware/navigation) against the topology and an independent 3D roller.
superball_test(test_flop_odometry unit/test_flop_odometry.cpp)
target_link_libraries(test_flop_odometry PRIVATE sb_firmware)
# The one freshness rule (firmware/common/freshness.hpp) and the receive discipline built on it.
superball_test(test_freshness unit/test_freshness.cpp)
target_link_libraries(test_freshness PRIVATE sb_firmware)
superball_test(test_receive_discipline unit/test_receive_discipline.cpp)
target_link_libraries(test_receive_discipline PRIVATE sb_can_drives)

# ---- hal/linux backends ----------------------------------------------------------------------
superball_test(test_file_policy_store hal/test_file_policy_store.cpp)
target_link_libraries(test_file_policy_store PRIVATE sb_hal_linux)
# The IIO IMU backend against fake device trees in a temporary directory.
superball_test(test_iio_imu hal/test_iio_imu.cpp)
target_link_libraries(test_iio_imu PRIVATE sb_hal_linux)
superball_test(test_monotonic_clock hal/test_monotonic_clock.cpp)
target_link_libraries(test_monotonic_clock PRIVATE sb_hal_linux)
superball_test(test_getrandom_entropy hal/test_getrandom_entropy.cpp)
target_link_libraries(test_getrandom_entropy PRIVATE sb_hal_linux)

# superball_vcan_test(name target [args...]): runs a test binary that needs a real vcan0 as ONE
# ctest entry, through tools/vcan-sandbox (a user-mode-linux boot of ~5 s when the host kernel
# has no CAN; the host itself when it has). One entry per binary, not per gtest case, because
# every entry pays for a boot; RUN_SERIAL because the sandbox has one CPU. The binary's exit
# status is the entry's, and its output streams into ctest's log (--output-on-failure shows it).
set(SUPERBALL_VCAN_TIMEOUT_S 300 CACHE STRING "Wall-time limit of one vcan sandbox test")
function(_superball_sandbox_test name ifaces target)
  if(CMAKE_CROSSCOMPILING)
    return()  # the sandbox runs host binaries
  endif()
  set(_iface_args "")
  foreach(_iface IN LISTS ifaces)
    list(APPEND _iface_args --iface ${_iface})
  endforeach()
  add_test(NAME ${name}
           COMMAND ${PROJECT_SOURCE_DIR}/tools/vcan-sandbox --timeout ${SUPERBALL_VCAN_TIMEOUT_S}
                   ${_iface_args} -- $<TARGET_FILE:${target}> ${ARGN})
  math(EXPR _ctest_timeout "${SUPERBALL_VCAN_TIMEOUT_S} + 30")
  set_tests_properties(${name} PROPERTIES LABELS vcan RUN_SERIAL TRUE TIMEOUT ${_ctest_timeout})
endfunction()
function(superball_vcan_test name target)
  _superball_sandbox_test(${name} vcan0 ${target} ${ARGN})
endfunction()
# The same with the six drive buses vcan1..vcan6 beside vcan0 (strut-fw --drives cia402).
function(superball_drive_bus_vcan_test name target)
  _superball_sandbox_test(${name} "vcan0;vcan1;vcan2;vcan3;vcan4;vcan5;vcan6" ${target} ${ARGN})
endfunction()
# Label perf: a wall-clock figure with its own bound (missed deadlines, speed), which a busy
# machine fails while the product is right; `tools/superball test` leaves these out, `ctest -L
# perf` runs them.
function(_superball_perf name)
  if(TEST ${name})
    get_test_property(${name} LABELS _labels)
    set_tests_properties(${name} PROPERTIES LABELS "${_labels};perf")
  endif()
endfunction()
function(superball_vcan_perf_test name target)
  superball_vcan_test(${name} ${target} ${ARGN})
  _superball_perf(${name})
endfunction()
function(superball_drive_bus_vcan_perf_test name target)
  superball_drive_bus_vcan_test(${name} ${target} ${ARGN})
  _superball_perf(${name})
endfunction()

# test_socketcan is not gtest-discovered: its cases need vcan0, which only the sandbox has.
add_executable(test_socketcan hal/test_socketcan.cpp)
superball_defaults(test_socketcan)
target_link_libraries(test_socketcan PRIVATE sb_hal_linux GTest::gtest_main)
superball_vcan_test(vcan.socketcan test_socketcan)
# The one case that belongs on the host: a kernel without CAN gets a clear error.
add_test(NAME hal.socketcan.no_kernel_can
         COMMAND test_socketcan --gtest_filter=SocketCanNoKernelCan.*)

# The control step's cost, natively or under qemu-user; run by hand (see the source), not a test.
add_executable(bench_strut_step unit/bench_strut_step.cpp)
superball_defaults(bench_strut_step)
target_link_libraries(bench_strut_step PRIVATE sb_firmware)

# Frame rates through vcan0, single vs batched syscalls; run by hand (see the source), not a test.
add_executable(bench_socketcan hal/bench_socketcan.cpp)
superball_defaults(bench_socketcan)
target_link_libraries(bench_socketcan PRIVATE sb_hal_linux)

# A cross build (arm64, armhf presets) stops here, after strut-fw's own tests in tests/protocol:
# everything below needs the simulator or the host tools.
if(SUPERBALL_FIRMWARE_ONLY)
  add_subdirectory(protocol)
  return()
endif()
add_subdirectory(sim)

# ---- policies: pool files, the table generator, the built-in pool -----------------------------
superball_test(test_pool_file policies/test_pool_file.cpp)
target_link_libraries(test_pool_file PRIVATE sb_policies_io sb_builtin_pool
                                             nlohmann_json::nlohmann_json)
add_dependencies(test_pool_file superball-poolgen superball-seedpool)
target_compile_definitions(test_pool_file PRIVATE
  SB_BUILTIN_POOL_FILE="$<TARGET_PROPERTY:sb_builtin_pool,SUPERBALL_POOL_FILE>"
  SB_SEED_POOL_FILE="${PROJECT_SOURCE_DIR}/policies/pools/seed_handwritten.json"
  SB_POOLGEN="$<TARGET_FILE:superball-poolgen>"
  SB_SEEDPOOL="$<TARGET_FILE:superball-seedpool>")

# Signed pools with libsodium: key files, signing, the board's check, rotation, the CLI verbs.
superball_test(test_pool_signing policies/test_pool_signing.cpp)
target_link_libraries(test_pool_signing PRIVATE sb_pool_signing sb_hal_linux)
add_dependencies(test_pool_signing superball_cli)
target_compile_definitions(test_pool_signing PRIVATE
  SB_DEFAULT_POOL_FILE="${PROJECT_SOURCE_DIR}/policies/pools/default.json"
  SB_SUPERBALL="$<TARGET_FILE:superball_cli>")

# ---- CAN protocol tools, CAN drives, strut-fw (tests in tests/protocol) -------------------------
# tools/protocol is added here until tools/CMakeLists.txt adds it itself (then this is skipped).
if(NOT TARGET superball-protocol-gen)
  add_subdirectory(${PROJECT_SOURCE_DIR}/tools/protocol ${PROJECT_BINARY_DIR}/tools/protocol)
endif()
add_subdirectory(protocol)

# Option parsers of the host CLI, and the check of the demo's summary that `tools/superball test`
# runs (it must fail on a broken summary).
superball_test(test_kill_spec cli/test_kill_spec.cpp)
target_link_libraries(test_kill_spec PRIVATE sb_cli_parse)
superball_test(test_drive_fault_spec cli/test_drive_fault_spec.cpp)
target_link_libraries(test_drive_fault_spec PRIVATE sb_cli_parse)
superball_test(test_board_emulation cli/test_board_emulation.cpp)
target_link_libraries(test_board_emulation PRIVATE sb_cli_parse)
superball_test(test_command_line cli/test_command_line.cpp)
target_link_libraries(test_command_line PRIVATE sb_cli_parse)
add_test(NAME tools.check_demo_summary
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_check_demo_summary.sh
                 ${PROJECT_SOURCE_DIR}/tools/lib/check-demo-summary)
add_test(NAME tools.run_firmware_config
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_run_firmware_config.sh
                 $<TARGET_FILE:superball_cli>)
add_test(NAME tools.train_from_pool
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_train_from_pool.sh
                 $<TARGET_FILE:superball_cli> ${PROJECT_SOURCE_DIR}/policies/pools/evolved_0.3mps.json
                 ${PROJECT_SOURCE_DIR})

# The firmware in closed loop with the virtual robot (in-process lockstep runner).
superball_test(test_closed_loop lockstep/test_closed_loop.cpp)
target_link_libraries(test_closed_loop PRIVATE sb_lockstep sb_builtin_pool sb_policies_io)
target_compile_definitions(test_closed_loop PRIVATE
  SB_SEED_POOL_FILE="${PROJECT_SOURCE_DIR}/policies/pools/seed_handwritten.json"
  SB_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/lockstep/data")

superball_test(test_agreement_meter lockstep/test_agreement_meter.cpp)
target_link_libraries(test_agreement_meter PRIVATE sb_lockstep)
superball_test(test_closed_loop_jitter lockstep/test_closed_loop_jitter.cpp)
target_link_libraries(test_closed_loop_jitter PRIVATE sb_lockstep sb_builtin_pool)
superball_test(test_closed_loop_recovery lockstep/test_closed_loop_recovery.cpp)
target_link_libraries(test_closed_loop_recovery PRIVATE sb_lockstep sb_builtin_pool sb_policies_io)
target_compile_definitions(test_closed_loop_recovery PRIVATE
  SB_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/lockstep/data")
# Not a test: finds the start states the recovery regression tests begin from.
add_executable(rest_shape_search lockstep/rest_shape_search.cpp)
superball_defaults(rest_shape_search)
target_link_libraries(rest_shape_search PRIVATE sb_sim sb_firmware)
# Not a test: flop odometry against the simulator's ground truth on a closed-loop run.
add_executable(flop_odometry_probe lockstep/flop_odometry_probe.cpp)
superball_defaults(flop_odometry_probe)
target_link_libraries(flop_odometry_probe PRIVATE sb_lockstep sb_builtin_pool)
superball_test(test_run_figures lockstep/test_run_figures.cpp)
target_link_libraries(test_run_figures PRIVATE sb_lockstep)

# Its speed against `superball sim bench`: wall-clock, so alone and only judged when optimised.
add_executable(test_closed_loop_speed lockstep/test_closed_loop_speed.cpp)
superball_defaults(test_closed_loop_speed)
target_link_libraries(test_closed_loop_speed PRIVATE sb_lockstep sb_builtin_pool GTest::gtest_main)
if(CMAKE_BUILD_TYPE MATCHES "^(Release|RelWithDebInfo)$" AND NOT SUPERBALL_SANITIZE)
  target_compile_definitions(test_closed_loop_speed PRIVATE SB_OPTIMISED_BUILD=1)
else()
  target_compile_definitions(test_closed_loop_speed PRIVATE SB_OPTIMISED_BUILD=0)
endif()
add_test(NAME perf.closed_loop_speed COMMAND test_closed_loop_speed)
set_tests_properties(perf.closed_loop_speed PROPERTIES LABELS perf RUN_SERIAL TRUE)

# ---- training: coevolution, sine baseline (tests in tests/train) --------------------------------
add_subdirectory(train)

# ---- HIL on vcan: the virtual robot and six strut-fw processes (tests/hil) ---------------------
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/hil/CMakeLists.txt)
  add_subdirectory(hil)
endif()

# ---- the portable core on a bare-metal Cortex-M4F (preset cortex-m4, firmware/baremetal) ------
# Its own build directory inside this one; the first run builds the core (about a minute).
find_program(SUPERBALL_ARM_NONE_EABI_GXX arm-none-eabi-g++)
if(SUPERBALL_ARM_NONE_EABI_GXX)
  add_test(NAME baremetal.cortex_m4
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/baremetal/check_cortex_m4.sh ${PROJECT_SOURCE_DIR}
                   ${PROJECT_BINARY_DIR}/cortex-m4)
  set_tests_properties(baremetal.cortex_m4 PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE)
endif()

# ---- code style: clang-format over every C++ file (clang-tidy is `tools/superball lint`) ------
add_test(NAME lint.format COMMAND ${PROJECT_SOURCE_DIR}/tools/lint --format-only)

# ---- policy-pool upload over CAN (firmware/upload, tools/upload) -------------------------------
add_subdirectory(upload)

# ---- superball replay (tools/replay): the page in headless Chromium ---------------------------
add_subdirectory(replay)

# ---- board packages flashed over SSH (tools/flash) ---------------------------------------------
add_subdirectory(flash)
