# The closed loop in one process: the real firmware against the virtual robot.
add_library(sb_lockstep STATIC
  agreement_meter.cpp
  recovery_meter.cpp
  run_figures.cpp
  stop_meter.cpp
  lockstep_runner.cpp
  navigator.cpp
  virtual_hardware.cpp
)
superball_defaults(sb_lockstep)
target_link_libraries(sb_lockstep PUBLIC sb_sim sb_bus sb_firmware)
