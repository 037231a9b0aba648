# The Bullet virtual SUPERball. Bullet, Eigen and nlohmann-json stay private: the public headers
# (virtual_robot.hpp, config/sim_config.hpp, episode/episode.hpp) need only the standard library,
# hal and firmware/topology.
add_library(sb_sim STATIC
  config/sim_config.cpp
  config/sim_config_json.cpp
  physics/cable_network.cpp
  physics/fault_schedule.cpp
  physics/ground.cpp
  physics/motor.cpp
  physics/pose.cpp
  physics/rod_clearance.cpp
  physics/rod_world.cpp
  sensing/contact_sensors.cpp
  sensing/virtual_imu.cpp
  terrain/terrain.cpp
  virtual_robot.cpp
  episode/random_commands.cpp
  episode/trajectory_logger.cpp
  episode/trajectory_meta.cpp
  episode/episode.cpp
)
superball_defaults(sb_sim)
target_include_directories(sb_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sb_sim
  PUBLIC sb_topology sb_hal
  PRIVATE PkgConfig::BULLET Eigen3::Eigen nlohmann_json::nlohmann_json)

# Owned by the bus, CANopen drive, lockstep and HIL work; picked up when present.
foreach(part bus canopen lockstep hil)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
