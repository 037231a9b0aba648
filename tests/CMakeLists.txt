include(GoogleTest)

function(superball_test name)
  add_executable(${name} ${ARGN})
  superball_defaults(${name})
  target_link_libraries(${name} PRIVATE GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30)
endfunction()

superball_test(test_topology unit/test_topology.cpp)
target_link_libraries(test_topology PRIVATE sb_topology)
