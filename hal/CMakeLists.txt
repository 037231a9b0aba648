# Hardware interfaces: header-only, the only thing the firmware depends on.
add_library(sb_hal INTERFACE)
target_include_directories(sb_hal INTERFACE ${PROJECT_SOURCE_DIR})
target_compile_features(sb_hal INTERFACE cxx_std_20)

# Real Linux backends (SocketCAN, monotonic clock, file-backed A/B store) live in hal/linux.
if(NOT SUPERBALL_BARE_METAL AND NOT SUPERBALL_HOST_TOOLS_ONLY
   AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/linux/CMakeLists.txt)
  add_subdirectory(linux)
endif()
