# sb_train: coevolution bookkeeping (no physics), the sine driver, and ctest-sized trainings.
superball_test(test_train_coevolution test_coevolution.cpp)
target_link_libraries(test_train_coevolution PRIVATE sb_train)

superball_test(test_train_sine_driver test_sine_driver.cpp)
target_link_libraries(test_train_sine_driver PRIVATE sb_train)

superball_test(test_training test_training.cpp)
target_link_libraries(test_training PRIVATE sb_train sb_policies_io)
target_compile_definitions(test_training PRIVATE
  SB_STRAINING_POOL_FILE="${PROJECT_SOURCE_DIR}/policies/pools/evolved_0.2mps.json")

superball_test(test_train_parallel test_parallel.cpp)
target_link_libraries(test_train_parallel PRIVATE sb_train)
