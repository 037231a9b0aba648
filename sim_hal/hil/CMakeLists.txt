# The virtual robot served over a real CAN bus (SocketCAN / vcan) to six strut-fw processes.
add_library(sb_hil STATIC
  robot_server.cpp
  server_loop.cpp
  status_tracker.cpp
)
superball_defaults(sb_hil)
target_link_libraries(sb_hil PUBLIC sb_sim sb_lockstep sb_bus sb_firmware sb_hal_linux)
