# strut-fw: the board image's process. Embedded rules like the firmware (no exceptions, no RTTI);
# beyond the firmware it links the Linux hal backends and the generated built-in pool table.

# The config file reader on its own: the host's closed-loop runs read a board's file too.
add_library(sb_fw_config_file STATIC config_file.cpp)
superball_embedded_defaults(sb_fw_config_file)
target_link_libraries(sb_fw_config_file PUBLIC sb_firmware)

add_library(sb_strut_fw_app STATIC
  args.cpp
  batched_can_port.cpp
  board_store.cpp
  board_watchdog.cpp
  drive_bus_log.cpp
  realtime.cpp
  run_stats.cpp
  shutdown_signal.cpp
  strut_fw.cpp
  thread_worker.cpp
  version_banner.cpp
  watchdog_choice.cpp
)
superball_embedded_defaults(sb_strut_fw_app)
# The image's version, read from git at every build (cmake/FirmwareVersion.cmake).
superball_firmware_version_library(sb_firmware_version)
target_link_libraries(sb_strut_fw_app PUBLIC sb_firmware sb_fw_config_file sb_can_drives sb_hal_linux sb_builtin_pool
                                             sb_robot_key sb_firmware_version Threads::Threads)

add_executable(strut-fw main.cpp)
superball_embedded_defaults(strut-fw)
target_link_libraries(strut-fw PRIVATE sb_strut_fw_app)
