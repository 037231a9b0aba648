# Virtual CiA 402 drives (CANopen nodes) for the drive buses of the HIL server: host code, so it
# may allocate; it shares only the spec constants with the board's master (firmware/drives/cia402).
add_library(sb_canopen_sim STATIC
  object_dictionary.cpp
  sdo_server.cpp
  cia402_state_machine.cpp
  pdo.cpp
  virtual_cia402_drive.cpp
  virtual_drive_bus.cpp
)
superball_defaults(sb_canopen_sim)
target_include_directories(sb_canopen_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sb_canopen_sim PUBLIC sb_hal)
