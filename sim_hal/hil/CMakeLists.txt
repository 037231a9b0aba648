# The virtual robot served over a real CAN bus (SocketCAN / vcan) to six strut-fw processes.
add_library(sb_hil STATIC
  drive_buses.cpp
  robot_server.cpp
  server_port.cpp
  server_loop.cpp
  status_tracker.cpp
)
superball_defaults(sb_hil)
target_link_libraries(sb_hil PUBLIC sb_sim sb_lockstep sb_bus sb_firmware sb_hal_linux sb_canopen_sim sb_can_drives)
