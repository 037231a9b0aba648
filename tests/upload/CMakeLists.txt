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
endif()
