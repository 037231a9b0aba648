# superball replay: a run as one self-contained HTML page with three.js inlined.
include(${PROJECT_SOURCE_DIR}/cmake/ThreeJs.cmake)

add_library(sb_replay STATIC
  run_table.cpp
  markers.cpp
  replay_data.cpp
  replay_page.cpp
  replay_serve.cpp
)
superball_defaults(sb_replay)
target_include_directories(sb_replay PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sb_replay PUBLIC sb_topology sb_protocol_tools nlohmann_json::nlohmann_json)
# The page's own files are read from the source tree, three.js from the build's verified copy.
target_compile_definitions(sb_replay PRIVATE
  SB_REPLAY_PAGE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/page"
  SB_REPLAY_THREE_DIR="${SUPERBALL_THREE_BUILD_DIR}")
