# Host tools. The CLI composes the layers; every verb is one cmd_*.cpp.
# Option parsers the verbs share, in a library of their own so tests can link them.
add_library(sb_cli_parse STATIC cli/board_emulation.cpp cli/command_line.cpp cli/drive_fault_spec.cpp
                                cli/kill_spec.cpp)
superball_defaults(sb_cli_parse)
# A recorded command names paths relative to this tree, whichever machine trained.
set_source_files_properties(cli/command_line.cpp PROPERTIES
                            COMPILE_DEFINITIONS SB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(sb_cli_parse PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sb_cli_parse PUBLIC sb_lockstep)

add_executable(superball_cli
  cli/main.cpp
  cli/commands.cpp
  cli/progress.cpp
  cli/sim_options.cpp
  cli/cmd_sim.cpp
  cli/cmd_run.cpp
  cli/run_options.cpp
  cli/run_summary_json.cpp
  cli/cmd_keys.cpp
  cli/cmd_pool.cpp
  cli/pool_acceptance.cpp
  cli/cmd_command.cpp
  cli/cmd_estop.cpp
  cli/cmd_upload.cpp
  cli/command_bus.cpp
  cli/cmd_upload_pools.cpp
)
set_target_properties(superball_cli PROPERTIES OUTPUT_NAME superball)
superball_defaults(superball_cli)
target_include_directories(superball_cli PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(superball_cli PRIVATE sb_cli_parse sb_sim sb_lockstep sb_policies_io sb_builtin_pool CLI11::CLI11 nlohmann_json::nlohmann_json
                                            Threads::Threads sb_pool_signing sb_hal_linux sb_fw_config_file)

foreach(part protocol train upload replay)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
target_link_libraries(superball_cli PRIVATE sb_upload_client sb_robot_key)
# superball replay (tools/replay).
target_sources(superball_cli PRIVATE replay/cmd_replay.cpp)
target_link_libraries(superball_cli PRIVATE sb_replay)

# superball hil serve|run: the virtual robot on a real bus, and the six strut-fw processes.
target_sources(superball_cli PRIVATE
  cli/cmd_hil.cpp
  cli/hil_children.cpp
  cli/hil_json.cpp
  cli/hil_monitor.cpp
  cli/hil_options.cpp
  cli/hil_drive_buses.cpp
  cli/hil_run.cpp
  cli/hil_run_boards.cpp
  cli/hil_run_summary.cpp
  cli/hil_serve.cpp
  cli/hil_status_line.cpp
  cli/hil_stop_signal.cpp
  cli/hil_storm.cpp
)
target_link_libraries(superball_cli PRIVATE sb_hil)
if(TARGET strut-fw)
  # hil run starts the strut-fw built beside it (--strut-fw overrides).
  target_compile_definitions(superball_cli PRIVATE SB_STRUT_FW_PATH="$<TARGET_FILE:strut-fw>")
  add_dependencies(superball_cli strut-fw)
endif()
