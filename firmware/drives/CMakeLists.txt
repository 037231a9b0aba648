# CAN-backed hal drives and endcap sensors: what strut-fw uses when the motor drives and the endcap
# sensors sit on the bus (the virtual robot in HIL). No heap and no exceptions, like the firmware.
add_library(sb_can_drives STATIC
  can_endcap_sensor_pair.cpp
  can_muscle_drive_bank.cpp
  cia402/bringup_sequence.cpp
  cia402/cia402_drive_bank.cpp
  cia402/cia402_profile.cpp
  cia402/sdo_client.cpp
)
# RTTI stays on, as in hal/linux: these classes' vtables (and so their typeinfo) are emitted here,
# and UBSan's vptr check in the tests needs that typeinfo.
superball_defaults(sb_can_drives)
target_compile_options(sb_can_drives PRIVATE -fno-exceptions)
target_link_libraries(sb_can_drives PUBLIC sb_firmware)
