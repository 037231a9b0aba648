# The in-process CAN bus and exact on-wire frame length (bus load).
add_library(sb_bus STATIC frame_bits.cpp in_process_bus.cpp)
superball_defaults(sb_bus)
target_include_directories(sb_bus PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sb_bus PUBLIC sb_hal)
