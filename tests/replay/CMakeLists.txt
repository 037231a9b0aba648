# superball replay: the packing and markers in C++, and the page itself in headless Chromium.
superball_test(test_replay_data test_replay_data.cpp)
target_link_libraries(test_replay_data PRIVATE sb_replay)
target_compile_definitions(test_replay_data PRIVATE
  SB_REPLAY_TEST_RUN="${CMAKE_CURRENT_SOURCE_DIR}/data")
# The HIL server's trajectory (what `hil run --log-dir` writes) on a fake port.
if(TARGET sb_hil)
  superball_test(test_replay_hil_trajectory test_replay_hil_trajectory.cpp)
  target_link_libraries(test_replay_hil_trajectory PRIVATE sb_replay sb_hil)
endif()

# The committed run (data/) was made by
#   superball run --duration 11 --targets "8,0;8,8" --seed 1 --trajectory data/trajectory.csv \
#     --trajectory-rate 10 --json --quiet > data/summary.json
# Screenshots and the page land in <build>/tests/replay/browser/. Exit 77 = no Chromium: skipped.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME replay.browser
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/browser_check.py
                 --superball $<TARGET_FILE:superball_cli> --run ${CMAKE_CURRENT_SOURCE_DIR}/data
                 --out ${CMAKE_CURRENT_BINARY_DIR}/browser)
set_tests_properties(replay.browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120 LABELS browser)
