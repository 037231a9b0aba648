# The host's side of the CAN policy-pool upload (tools/upload/upload_client.hpp); the board's is
# firmware/upload. Host code: allocates, but keeps no transport or clock of its own.
add_library(sb_upload_client STATIC upload_client.cpp command_client.cpp activation.cpp)
superball_defaults(sb_upload_client)
target_include_directories(sb_upload_client PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sb_upload_client PUBLIC sb_firmware)
