# The policy-pool upload over CAN: its frames, the board's UploadServer, the host's UploadClient.
superball_test(test_upload_messages test_upload_messages.cpp)
target_link_libraries(test_upload_messages PRIVATE sb_firmware)
superball_test(test_upload_server test_upload_server.cpp)
target_link_libraries(test_upload_server PRIVATE sb_firmware)
superball_test(test_upload_bus test_upload_bus.cpp)
target_link_libraries(test_upload_bus PRIVATE sb_upload_client sb_bus)
