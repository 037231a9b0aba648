# The CAN protocol's generated files, the DBC reader and candump decoder, the CAN-backed drives
# and sensors, and strut-fw.

# CAN drive bank and endcap sensor pair on the in-memory port, alone and under a StrutNode.
superball_test(test_can_drives test_can_drives.cpp)
target_link_libraries(test_can_drives PRIVATE sb_can_drives)
# Own binary: it replaces the global operator new/delete to count heap use.
superball_test(test_can_drives_alloc test_can_drives_alloc.cpp)
target_link_libraries(test_can_drives_alloc PRIVATE sb_can_drives)

# The CiA 402 master (firmware/drives/cia402) against the CiA 301/402 specs: the unit
# conversions, the SDO client, the bring-up frame by frame and each fault reaction on scripted
# drives, under a StrutNode; and (own binary, it counts heap use) the step's allocations.
superball_test(test_cia402_units ../unit/test_cia402_units.cpp)
target_link_libraries(test_cia402_units PRIVATE sb_can_drives)
superball_test(test_cia402_sdo ../unit/test_cia402_sdo.cpp)
target_link_libraries(test_cia402_sdo PRIVATE sb_can_drives)
superball_test(test_cia402_bank ../unit/test_cia402_bank.cpp)
target_link_libraries(test_cia402_bank PRIVATE sb_can_drives)
superball_test(test_cia402_alloc ../unit/test_cia402_alloc.cpp)
target_link_libraries(test_cia402_alloc PRIVATE sb_can_drives)

# strut-fw: argument parsing, schedule, stats; and the process's own failure modes.
superball_test(test_strut_fw_app test_strut_fw_app.cpp)
target_link_libraries(test_strut_fw_app PRIVATE sb_strut_fw_app)
# strut-fw run as a process (through the emulator in a cross build, as ctest runs test binaries).
set(_strut_fw ${CMAKE_CROSSCOMPILING_EMULATOR} $<TARGET_FILE:strut-fw>)
add_test(NAME strut_fw.bus_cannot_open
         COMMAND ${CMAKE_COMMAND} "-DCMD=${_strut_fw};--bus;nosuchcan0;--strut;0"
                 -DEXPECT_RC=2 -DEXPECT_TEXT=nosuchcan0
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)
add_test(NAME strut_fw.bad_strut
         COMMAND ${CMAKE_COMMAND} "-DCMD=${_strut_fw};--strut;9"
                 -DEXPECT_RC=2 "-DEXPECT_TEXT=--strut must be a strut id 0..5"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)

# strut-fw's watchdog (a fake, a real notify socket, the device's magic close) and real-time setup.
superball_test(test_strut_fw_watchdog test_strut_fw_watchdog.cpp)
target_link_libraries(test_strut_fw_watchdog PRIVATE sb_strut_fw_app)
if(CMAKE_CROSSCOMPILING)
  target_compile_definitions(test_strut_fw_watchdog PRIVATE SB_TESTS_UNDER_EMULATOR=1)
endif()

# strut-fw --config: the field table, every range at both sides, the file syntax; and the real
# binary refusing a file with one bad field in one line, before it opens any bus.
superball_test(test_strut_fw_config test_strut_fw_config.cpp)
target_link_libraries(test_strut_fw_config PRIVATE sb_strut_fw_app)
add_test(NAME strut_fw.bad_config_field
         COMMAND ${CMAKE_COMMAND}
                 "-DCMD=${_strut_fw};--bus;vcan0;--strut;0;--config;${CMAKE_CURRENT_SOURCE_DIR}/data/strut_fw_bad_field.conf"
                 -DEXPECT_RC=2 "-DEXPECT_TEXT=:2: cycle_period_us = 0 is out of range 1000..100000"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)
add_test(NAME strut_fw.print_config COMMAND ${_strut_fw} --print-config)
set_tests_properties(strut_fw.print_config PROPERTIES PASS_REGULAR_EXPRESSION
                     "\ncycle_period_us = 10000\n.*\nrecovery\\.flop_fallbacks = 3\n")

# strut-fw's batched port on a fake batch port that fails: counted, reported by send(), and the
# node's bus-error fault in the next cycle.
superball_test(test_batched_can_port test_batched_can_port.cpp)
target_link_libraries(test_batched_can_port PRIVATE sb_strut_fw_app)
# --version names the build's target, its built-in pool and the key it trusts, marked when it is
# the build's test key (run under the emulator when cross).
string(REPLACE "." "\\." _triple_re "${SUPERBALL_TARGET_TRIPLE}")
if(SUPERBALL_ROBOT_PUBLIC_KEY)
  set(_robot_key_re "robot key: key id [0-9a-f]+\n")
else()
  set(_robot_key_re "robot key: TEST KEY \\(for tests only\\), key id [0-9a-f]+\n")
endif()
add_test(NAME strut_fw.version COMMAND strut-fw --version)
set_tests_properties(strut_fw.version PROPERTIES PASS_REGULAR_EXPRESSION
  "^strut-fw [0-9]+\\.[0-9]+\\.[0-9]+\\+[^\n]+\ncommit: [^\n]+\nbus firmware_version: 0x[0-9a-f][0-9a-f][0-9a-f][0-9a-f]\ntarget: ${_triple_re}\npool: version [0-9]+, crc32 0x[0-9a-f]+ \\(built in, from [^\n]+\\)\npool signed: [^\n]+\n${_robot_key_re}$")

# The rest needs the host tools (protocol generator, pool signing): not in a cross build.
if(SUPERBALL_FIRMWARE_ONLY)
  return()
endif()

# docs/superball.dbc against kMessages, and candump lines decoded through it.
superball_test(test_dbc test_dbc.cpp)
target_link_libraries(test_dbc PRIVATE sb_protocol_tools)
target_compile_definitions(test_dbc PRIVATE SB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
superball_test(test_candump_decoder test_candump_decoder.cpp)
target_link_libraries(test_candump_decoder PRIVATE sb_protocol_tools)
target_compile_definitions(test_candump_decoder PRIVATE SB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The committed docs/protocol.md and docs/superball.dbc are what the generator makes now.
add_test(NAME protocol.docs_up_to_date
         COMMAND ${CMAKE_COMMAND} -DGEN=$<TARGET_FILE:superball-protocol-gen>
                 -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/docs-check
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_protocol_docs.cmake)

# A third opinion on the DBC: Debian's python3-canmatrix (python3-cantools is not packaged).
# Debian's own interpreter, since that is where the package installs; skipped when it is absent.
find_program(SUPERBALL_DEBIAN_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(SUPERBALL_DEBIAN_PYTHON3)
  add_test(NAME protocol.dbc_canmatrix
           COMMAND ${SUPERBALL_DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_dbc_canmatrix.py
                   ${PROJECT_SOURCE_DIR}/docs/superball.dbc)
  set_tests_properties(protocol.dbc_canmatrix PROPERTIES SKIP_RETURN_CODE 77)
endif()

# strut-fw's store and key as the process composes them, with the build's test key.
superball_test(test_strut_fw_store test_strut_fw_store.cpp)
target_link_libraries(test_strut_fw_store PRIVATE sb_strut_fw_app sb_pool_signing)
add_dependencies(test_strut_fw_store superball_test_key)
target_compile_definitions(test_strut_fw_store PRIVATE
  SB_TEST_KEY_DIR="$<TARGET_PROPERTY:sb_robot_key,SUPERBALL_TEST_KEY_DIR>"
  SB_DEFAULT_POOL_FILE="${PROJECT_SOURCE_DIR}/policies/pools/default.json")

# strut-fw on a real SocketCAN vcan0 (through tools/vcan-sandbox, like superball_vcan_test):
# feedback and sensor frames in, status and setpoint frames out, decoded through the DBC; SIGTERM.
add_test(NAME vcan.strut_fw_smoke
         COMMAND ${PROJECT_SOURCE_DIR}/tools/vcan-sandbox --timeout ${SUPERBALL_VCAN_TIMEOUT_S}
                 -- ${CMAKE_CURRENT_SOURCE_DIR}/hil_strut_fw_smoke.sh $<TARGET_FILE:strut-fw>
                 $<TARGET_FILE:superball-protocol-gen> ${PROJECT_SOURCE_DIR}/docs/superball.dbc)
math(EXPR _strut_fw_smoke_timeout "${SUPERBALL_VCAN_TIMEOUT_S} + 30")
set_tests_properties(vcan.strut_fw_smoke PROPERTIES LABELS vcan RUN_SERIAL TRUE
                     TIMEOUT ${_strut_fw_smoke_timeout})

# strut-fw's store on vcan0: missing and read-only store directories, a foreign and a trusted
# signed slot. The trusted case signs with the build's test key, so only when that is compiled in.
if(NOT SUPERBALL_ROBOT_PUBLIC_KEY)
  add_test(NAME vcan.strut_fw_store
           COMMAND ${PROJECT_SOURCE_DIR}/tools/vcan-sandbox --timeout ${SUPERBALL_VCAN_TIMEOUT_S}
                   -- ${CMAKE_CURRENT_SOURCE_DIR}/strut_fw_store_vcan.sh $<TARGET_FILE:strut-fw>
                   $<TARGET_FILE:superball_cli>
                   $<TARGET_PROPERTY:sb_robot_key,SUPERBALL_TEST_KEY_DIR>
                   ${PROJECT_SOURCE_DIR}/policies/pools/default.json)
  set_tests_properties(vcan.strut_fw_store PROPERTIES LABELS vcan RUN_SERIAL TRUE
                       TIMEOUT ${_strut_fw_smoke_timeout})
endif()

# strut-fw's board options on vcan0: systemd's watchdog on a notify socket the script binds,
# SCHED_FIFO and locked memory as root, a --config cycle period, a missing watchdog device, and
# send failures (vcan0 down 0.3 s) counted and raising the bus-error fault.
add_test(NAME vcan.strut_fw_board
         COMMAND ${PROJECT_SOURCE_DIR}/tools/vcan-sandbox --timeout ${SUPERBALL_VCAN_TIMEOUT_S}
                 -- ${CMAKE_CURRENT_SOURCE_DIR}/strut_fw_board_vcan.sh $<TARGET_FILE:strut-fw>)
set_tests_properties(vcan.strut_fw_board PROPERTIES LABELS vcan RUN_SERIAL TRUE
                     TIMEOUT ${_strut_fw_smoke_timeout})

# A strut's drive bus decoded through the generated drive-bus DBC: a TPDO's statusword, position
# and current, the SDO answer, a heartbeat's state name.
add_test(NAME protocol.decode_drive_bus
         COMMAND superball-protocol-gen decode --dbc ${PROJECT_SOURCE_DIR}/docs/drive_bus.dbc
                 ${CMAKE_CURRENT_SOURCE_DIR}/sample_drive_candump.log)
set_tests_properties(protocol.decode_drive_bus PROPERTIES PASS_REGULAR_EXPRESSION
  "181 TPDO1_DRIVE1 statusword=5687 position_actual=2018208 current_actual=200.*701 HEARTBEAT_DRIVE1 nmt_state=5 \\(operational\\).*000 NMT command=1 \\(start\\) node_id=0")
if(SUPERBALL_DEBIAN_PYTHON3)
  add_test(NAME protocol.drive_dbc_canmatrix
           COMMAND ${SUPERBALL_DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_dbc_canmatrix.py
                   --drive-bus ${PROJECT_SOURCE_DIR}/docs/drive_bus.dbc)
  set_tests_properties(protocol.drive_dbc_canmatrix PROPERTIES SKIP_RETURN_CODE 77)
endif()

# The decode verb of superball-protocol-gen on a small capture.
add_test(NAME protocol.decode_cli
         COMMAND superball-protocol-gen decode --dbc ${PROJECT_SOURCE_DIR}/docs/superball.dbc
                 ${CMAKE_CURRENT_SOURCE_DIR}/sample_candump.log)
set_tests_properties(protocol.decode_cli PROPERTIES PASS_REGULAR_EXPRESSION
  "081 STRUT_STATUS_STRUT1 contact_lo=0 contact_hi=1 contact_valid=1 recovery=0 \\(none\\) recovery_gave_up=0 drives_settled=0 sequence=5 face=255 \\(unknown\\)")

# The e-stop semantics on vcan0 (estop_vcan.sh): e-stop while rolling, a board SIGKILLed and
# restarted boots held, a clear refused while `superball estop` asserts, a rogue and a replayed
# clear refused, then the signed clear and the robot rolls. Signed with the build's test key.
if(NOT SUPERBALL_ROBOT_PUBLIC_KEY)
  add_test(NAME vcan.estop
           COMMAND ${PROJECT_SOURCE_DIR}/tools/vcan-sandbox --timeout ${SUPERBALL_VCAN_TIMEOUT_S}
                   -- ${CMAKE_CURRENT_SOURCE_DIR}/estop_vcan.sh $<TARGET_FILE:strut-fw>
                   $<TARGET_FILE:superball_cli>
                   $<TARGET_PROPERTY:sb_robot_key,SUPERBALL_TEST_KEY_DIR>)
  math(EXPR _estop_vcan_timeout "${SUPERBALL_VCAN_TIMEOUT_S} + 30")
  set_tests_properties(vcan.estop PROPERTIES LABELS vcan RUN_SERIAL TRUE
                       TIMEOUT ${_estop_vcan_timeout})
endif()

# A second strut-fw claiming strut 3's id next to the HIL robot (duplicate_id_vcan.sh): both
# strut-3 boards count and flag it in their stats JSON.
add_test(NAME vcan.duplicate_id
         COMMAND ${PROJECT_SOURCE_DIR}/tools/vcan-sandbox --timeout ${SUPERBALL_VCAN_TIMEOUT_S}
                 -- ${CMAKE_CURRENT_SOURCE_DIR}/duplicate_id_vcan.sh $<TARGET_FILE:strut-fw>
                 $<TARGET_FILE:superball_cli>)
math(EXPR _duplicate_id_vcan_timeout "${SUPERBALL_VCAN_TIMEOUT_S} + 20")
set_tests_properties(vcan.duplicate_id PROPERTIES LABELS vcan RUN_SERIAL TRUE
                     TIMEOUT ${_duplicate_id_vcan_timeout})

# The e-stop under a garbage storm (estop_storm_vcan.sh): all six boards latch, name the host and
# hold while 2,000 random frames a second flood the bus.
add_test(NAME vcan.estop_storm
         COMMAND ${PROJECT_SOURCE_DIR}/tools/vcan-sandbox --timeout ${SUPERBALL_VCAN_TIMEOUT_S}
                 -- ${CMAKE_CURRENT_SOURCE_DIR}/estop_storm_vcan.sh $<TARGET_FILE:superball_cli>)
set_tests_properties(vcan.estop_storm PROPERTIES LABELS vcan RUN_SERIAL TRUE
                     TIMEOUT ${_duplicate_id_vcan_timeout})
# The same at 8,400 frames a second: with the robot's own frames, a 1 Mbit/s bus at 100 % load
# (bits as sent; 8,200 measured 98.8 %), the e-stop frames buried in it.
add_test(NAME vcan.estop_full_bus
         COMMAND ${PROJECT_SOURCE_DIR}/tools/vcan-sandbox --timeout ${SUPERBALL_VCAN_TIMEOUT_S}
                 -- ${CMAKE_CURRENT_SOURCE_DIR}/estop_storm_vcan.sh $<TARGET_FILE:superball_cli> 8400)
set_tests_properties(vcan.estop_full_bus PROPERTIES LABELS vcan RUN_SERIAL TRUE
                     TIMEOUT ${_duplicate_id_vcan_timeout})
