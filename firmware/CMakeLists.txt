# The strut application. Depends on hal interfaces only; never on Bullet or host libraries.
add_library(sb_topology INTERFACE)
target_include_directories(sb_topology INTERFACE ${PROJECT_SOURCE_DIR})
target_compile_features(sb_topology INTERFACE cxx_std_20)

# Protocol, state estimation, pooling agents, safety and StrutNode: no heap, no exceptions.
add_library(sb_firmware STATIC
  command/command_server.cpp
  command/signed_command.cpp
  control/key_record.cpp
  control/pool.cpp
  control/pool_trust.cpp
  control/recovery.cpp
  navigation/flop_odometry.cpp
  navigation/odometry_estimate.cpp
  protocol/messages.cpp
  safety/safety_record.cpp
  safety/target_guard.cpp
  state/contact_assembler.cpp
  state/face_estimator.cpp
  strut_node.cpp
  upload/upload_server.cpp
)
superball_embedded_defaults(sb_firmware)
target_include_directories(sb_firmware PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sb_firmware PUBLIC sb_hal sb_topology)

# CAN-backed drives and endcap sensors, and the strut-fw process that runs a board on a bus.
# The generators' host build needs the core alone; a bare-metal build gets its own image instead
# of strut-fw (a Linux process).
if(SUPERBALL_HOST_TOOLS_ONLY)
  return()
endif()
add_subdirectory(drives)
if(SUPERBALL_BARE_METAL)
  add_subdirectory(baremetal)
else()
  add_subdirectory(app)
endif()
