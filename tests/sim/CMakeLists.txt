# Tests of the Bullet virtual SUPERball (sim_hal). Tests that reach into Bullet-backed internals
# link Bullet themselves; the rest see only the public headers.
superball_test(test_sim_config test_sim_config.cpp)
target_link_libraries(test_sim_config PRIVATE sb_sim nlohmann_json::nlohmann_json)
target_compile_definitions(test_sim_config PRIVATE SB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

superball_test(test_sim_cable_motor test_sim_cable_motor.cpp)
target_link_libraries(test_sim_cable_motor PRIVATE sb_sim)

superball_test(test_sim_settling test_sim_settling.cpp)
target_link_libraries(test_sim_settling PRIVATE sb_sim)

superball_test(test_sim_sensing test_sim_sensing.cpp)
target_link_libraries(test_sim_sensing PRIVATE sb_sim)

superball_test(test_sim_determinism test_sim_determinism.cpp)
target_link_libraries(test_sim_determinism PRIVATE sb_sim)

superball_test(test_sim_terrain test_sim_terrain.cpp)
target_link_libraries(test_sim_terrain PRIVATE sb_sim PkgConfig::BULLET)

superball_test(test_sim_faults test_sim_faults.cpp)
target_link_libraries(test_sim_faults PRIVATE sb_sim)

superball_test(test_sim_stability test_sim_stability.cpp)
target_link_libraries(test_sim_stability PRIVATE sb_sim)

superball_test(test_sim_episode test_sim_episode.cpp)
target_link_libraries(test_sim_episode PRIVATE sb_sim)

# Own binary: it interposes malloc to count heap use.
superball_test(test_sim_alloc test_sim_alloc.cpp)
target_link_libraries(test_sim_alloc PRIVATE sb_sim)

superball_test(test_frame_bits test_frame_bits.cpp)
target_link_libraries(test_frame_bits PRIVATE sb_bus)

superball_test(test_in_process_bus test_in_process_bus.cpp)
target_link_libraries(test_in_process_bus PRIVATE sb_bus)

superball_test(test_sim_rod_contact test_sim_rod_contact.cpp)
target_link_libraries(test_sim_rod_contact PRIVATE sb_sim PkgConfig::BULLET)

# The virtual CiA 402 drive (sim_hal/canopen) against the CiA 301 / 402 tables.
foreach(part state_machine sdo drive)
  superball_test(test_virtual_cia402_${part} test_virtual_cia402_${part}.cpp)
  target_link_libraries(test_virtual_cia402_${part} PRIVATE sb_canopen_sim)
endforeach()

superball_test(test_virtual_imu test_virtual_imu.cpp)
target_link_libraries(test_virtual_imu PRIVATE sb_sim)
