# Policy pools: the pool file format (host), the table generator, the built-in pool table.

if(NOT TARGET CLI11::CLI11)
  message(FATAL_ERROR "policies/ needs CLI11 (Debian: libcli11-dev)")
endif()

# Pool files: read, validate, write. Host only (exceptions, nlohmann-json kept private).
add_library(sb_policies_io STATIC pool_file.cpp)
superball_defaults(sb_policies_io)
target_include_directories(sb_policies_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sb_policies_io PUBLIC sb_firmware PRIVATE nlohmann_json::nlohmann_json)

# superball-poolgen: pool file -> C++ table.
add_executable(superball-poolgen generator/main.cpp generator/emit_table.cpp)
superball_defaults(superball-poolgen)
target_link_libraries(superball-poolgen PRIVATE sb_policies_io nlohmann_json::nlohmann_json
                                                CLI11::CLI11)

# superball-seedpool: the hand-written seed pool, derived from the canonical geometry.
add_executable(superball-seedpool tools/make_seed_pool.cpp)
superball_defaults(superball-seedpool)
target_link_libraries(superball-seedpool PRIVATE sb_policies_io nlohmann_json::nlohmann_json
                                                 CLI11::CLI11)

# The built-in pool: SUPERBALL_POOL_FILE compiled into a constant table (policies/generated_pool.hpp).
# A cross build cannot run the tool it compiles: point SUPERBALL_POOLGEN at a host build of it.
set(SUPERBALL_POOLGEN "" CACHE FILEPATH "Host superball-poolgen to use instead of building one")
if(SUPERBALL_POOLGEN)
  set(_poolgen ${SUPERBALL_POOLGEN})
else()
  set(_poolgen superball-poolgen)
endif()

cmake_path(ABSOLUTE_PATH SUPERBALL_POOL_FILE BASE_DIRECTORY ${PROJECT_SOURCE_DIR} NORMALIZE
           OUTPUT_VARIABLE SUPERBALL_POOL_FILE_ABS)
if(NOT EXISTS ${SUPERBALL_POOL_FILE_ABS})
  message(FATAL_ERROR "SUPERBALL_POOL_FILE ${SUPERBALL_POOL_FILE_ABS} does not exist")
endif()
# The table names its source relative to the tree, so the same pool gives the same object file
# in every build directory.
cmake_path(IS_PREFIX PROJECT_SOURCE_DIR ${SUPERBALL_POOL_FILE_ABS} NORMALIZE _pool_in_tree)
if(_pool_in_tree)
  cmake_path(RELATIVE_PATH SUPERBALL_POOL_FILE_ABS BASE_DIRECTORY ${PROJECT_SOURCE_DIR}
             OUTPUT_VARIABLE _pool_label)
else()
  set(_pool_label ${SUPERBALL_POOL_FILE_ABS})
endif()

set(_generated_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_command(
  OUTPUT ${_generated_dir}/builtin_pool.cpp
  COMMAND ${_poolgen} --pool ${SUPERBALL_POOL_FILE_ABS} --out ${_generated_dir} --name builtin
          --source-label ${_pool_label}
  DEPENDS ${_poolgen} ${SUPERBALL_POOL_FILE_ABS}
  COMMENT "Generating the built-in pool table from ${_pool_label}"
  VERBATIM)

# Embedded-safe: a constant table; it needs only the fw::Pool type (header-only parts).
add_library(sb_builtin_pool STATIC ${_generated_dir}/builtin_pool.cpp generated_pool.hpp)
superball_embedded_defaults(sb_builtin_pool)
target_include_directories(sb_builtin_pool PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sb_builtin_pool PUBLIC sb_topology)
# For tests that compare the compiled table with its file: $<TARGET_PROPERTY:...,SUPERBALL_POOL_FILE>.
set_target_properties(sb_builtin_pool PROPERTIES SUPERBALL_POOL_FILE ${SUPERBALL_POOL_FILE_ABS})
