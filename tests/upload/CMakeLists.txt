# The policy-pool upload over CAN: its frames, the board's UploadServer, the host's UploadClient.
superball_test(test_upload_messages test_upload_messages.cpp)
target_link_libraries(test_upload_messages PRIVATE sb_firmware)
superball_test(test_upload_server test_upload_server.cpp)
target_link_libraries(test_upload_server PRIVATE sb_firmware)
superball_test(test_upload_bus test_upload_bus.cpp)
target_link_libraries(test_upload_bus PRIVATE sb_upload_client sb_bus)

# `superball upload` to six strut-fw processes on vcan0 (through tools/vcan-sandbox). The pool is
# signed with the build's test key, so only when that is the key compiled in.
if(NOT SUPERBALL_ROBOT_PUBLIC_KEY)
  add_test(NAME vcan.upload
           COMMAND ${PROJECT_SOURCE_DIR}/tools/vcan-sandbox --timeout ${SUPERBALL_VCAN_TIMEOUT_S}
                   -- ${CMAKE_CURRENT_SOURCE_DIR}/upload_vcan.sh $<TARGET_FILE:strut-fw>
                   $<TARGET_FILE:superball_cli>
                   $<TARGET_PROPERTY:sb_robot_key,SUPERBALL_TEST_KEY_DIR>
                   ${PROJECT_SOURCE_DIR}/policies/pools/default.json)
  math(EXPR _upload_vcan_timeout "${SUPERBALL_VCAN_TIMEOUT_S} + 30")
  set_tests_properties(vcan.upload PROPERTIES LABELS vcan RUN_SERIAL TRUE
                       TIMEOUT ${_upload_vcan_timeout})
  # Activation, replays, a rogue key, two tools, a board killed mid-transfer, then hil run.
  add_test(NAME vcan.activate
           COMMAND ${PROJECT_SOURCE_DIR}/tools/vcan-sandbox --timeout ${SUPERBALL_VCAN_TIMEOUT_S}
                   -- ${CMAKE_CURRENT_SOURCE_DIR}/activate_vcan.sh $<TARGET_FILE:strut-fw>
                   $<TARGET_FILE:superball_cli>
                   $<TARGET_PROPERTY:sb_robot_key,SUPERBALL_TEST_KEY_DIR>
                   ${PROJECT_SOURCE_DIR}/policies/pools/default.json)
  set_tests_properties(vcan.activate PROPERTIES LABELS vcan RUN_SERIAL TRUE
                       TIMEOUT ${_upload_vcan_timeout})
  # 2,000 pool_query frames a second during a hil run: counted as refused beyond the rate, every
  # board runs to the end; prints each board's max_late_us (docs/RESULTS.md).
  add_test(NAME vcan.pool_query_flood
           COMMAND ${PROJECT_SOURCE_DIR}/tools/vcan-sandbox --timeout ${SUPERBALL_VCAN_TIMEOUT_S}
                   -- ${CMAKE_CURRENT_SOURCE_DIR}/pool_query_flood_vcan.sh
                   $<TARGET_FILE:superball_cli>
                   $<TARGET_PROPERTY:sb_robot_key,SUPERBALL_TEST_KEY_DIR>
                   ${PROJECT_SOURCE_DIR}/policies/pools/default.json 2000)
  set_tests_properties(vcan.pool_query_flood PROPERTIES LABELS vcan RUN_SERIAL TRUE
                       TIMEOUT ${_upload_vcan_timeout})
endif()

# libFuzzer over the board's UploadServer (fuzz_upload_server.cpp). clang builds it directly
# (the tree's compiler may be GCC, which has no libFuzzer); the test is a short seeded run from
# the committed corpus, new units going to a scratch directory so the corpus stays as committed.
# A long run by hand: build/<dir>/tests/upload/fuzz_upload_server -max_total_time=600 DIR corpus
find_program(SUPERBALL_CLANGXX NAMES clang++ clang++-14)
if(SUPERBALL_CLANGXX)
  set(_fuzz_bin ${CMAKE_CURRENT_BINARY_DIR}/fuzz_upload_server)
  set(_fuzz_sources
      ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_upload_server.cpp
      ${PROJECT_SOURCE_DIR}/firmware/upload/upload_server.cpp
      ${PROJECT_SOURCE_DIR}/firmware/protocol/messages.cpp
      ${PROJECT_SOURCE_DIR}/firmware/control/pool.cpp
      ${PROJECT_SOURCE_DIR}/firmware/control/pool_trust.cpp
      ${PROJECT_SOURCE_DIR}/firmware/control/key_record.cpp)
  file(GLOB _fuzz_headers ${PROJECT_SOURCE_DIR}/firmware/upload/*.hpp
       ${PROJECT_SOURCE_DIR}/firmware/protocol/*.hpp ${PROJECT_SOURCE_DIR}/firmware/control/*.hpp
       ${PROJECT_SOURCE_DIR}/tests/unit/*.hpp)
  add_custom_command(
    OUTPUT ${_fuzz_bin}
    COMMAND ${SUPERBALL_CLANGXX} -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined
            -fno-sanitize-recover=undefined -I${PROJECT_SOURCE_DIR} ${_fuzz_sources} -o ${_fuzz_bin}
    DEPENDS ${_fuzz_sources} ${_fuzz_headers}
    COMMENT "Building the UploadServer fuzzer with clang (libFuzzer, ASan, UBSan)"
    VERBATIM)
  add_custom_target(upload-fuzzer ALL DEPENDS ${_fuzz_bin})
  add_test(NAME fuzz.upload_server
           COMMAND sh -c "d=$(mktemp -d) && trap 'rm -rf \"$d\"' EXIT && \"$0\" -runs=30000 -seed=1 -print_final_stats=1 \"$d\" \"$1\""
                   ${_fuzz_bin} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_corpus)
endif()
superball_test(test_upload_client test_upload_client.cpp)
target_link_libraries(test_upload_client PRIVATE sb_upload_client)
superball_test(test_command_server test_command_server.cpp)
target_link_libraries(test_command_server PRIVATE sb_firmware)
superball_test(test_command_client test_command_client.cpp)
target_link_libraries(test_command_client PRIVATE sb_upload_client)
superball_test(test_background_store test_background_store.cpp)
target_link_libraries(test_background_store PRIVATE sb_firmware)
superball_test(test_thread_worker test_thread_worker.cpp)
target_link_libraries(test_thread_worker PRIVATE sb_strut_fw_app)
superball_test(test_activation test_activation.cpp)
target_link_libraries(test_activation PRIVATE sb_upload_client)
