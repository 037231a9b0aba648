# A strut board without Linux (the cortex-m4 preset): the portable core, sb_firmware and
# sb_can_drives on hal interfaces only, is built by firmware/CMakeLists.txt as static libraries;
# this adds strut-m4.elf, a bare-metal image of one StrutNode on in-memory ports for the MPS2 AN386
# board (Cortex-M4F), which qemu-system-arm runs to measure one step().
add_executable(strut-m4 main.cpp startup.cpp)
superball_embedded_defaults(strut-m4)
target_link_libraries(strut-m4 PRIVATE sb_firmware sb_can_drives sb_builtin_pool)
target_link_options(strut-m4 PRIVATE -T${CMAKE_CURRENT_SOURCE_DIR}/mps2_an386.ld -nostartfiles
                    --specs=nosys.specs -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/strut-m4.map)
set_target_properties(strut-m4 PROPERTIES SUFFIX .elf LINK_DEPENDS
                                          ${CMAKE_CURRENT_SOURCE_DIR}/mps2_an386.ld)
