# sb_train: cooperative coevolution of flop-and-roll pools and of the sine-wave baseline
# (host only). The CLI verb is tools/cli/cmd_train.cpp.
find_package(TBB REQUIRED)  # parallel.cpp: the episodes of a generation, one per task
add_library(sb_train STATIC
  checkpoint.cpp
  coevolution.cpp
  episode_spec.cpp
  flop_team.cpp
  learning_curve.cpp
  parallel.cpp
  sine_driver.cpp
  sine_team.cpp
  train_options.cpp
  train_run.cpp
  trainer.cpp
)
superball_defaults(sb_train)
target_include_directories(sb_train PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sb_train
  PUBLIC sb_lockstep sb_sim sb_policies_io Threads::Threads
  PRIVATE nlohmann_json::nlohmann_json TBB::tbb)

# The `superball train` verb: its source is the CLI's, its registration in cli/commands.cpp.
target_sources(superball_cli PRIVATE ${PROJECT_SOURCE_DIR}/tools/cli/cmd_train.cpp)
target_link_libraries(superball_cli PRIVATE sb_train)
