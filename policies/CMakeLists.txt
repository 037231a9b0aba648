# Policy pools: the pool file format (host), the table generator, the built-in pool table.

# A cross or bare-metal build only compiles the tables, with the generators of its host build
# (cmake/HostTools.cmake); everything else here is host code.
if(CMAKE_CROSSCOMPILING)
  set(_host_only OFF)
  set(_host_tools_target superball_host_tools)  # only orders the commands after it
else()
  set(_host_only ON)
  set(_host_tools_target "")
endif()

if(_host_only)
  if(NOT TARGET CLI11::CLI11)
    message(FATAL_ERROR "policies/ needs CLI11 (Debian: libcli11-dev)")
  endif()

  # Pool files: read, validate, write. Host only (exceptions, nlohmann-json kept private).
  add_library(sb_policies_io STATIC pool_file.cpp)
  superball_defaults(sb_policies_io)
  target_include_directories(sb_policies_io PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(sb_policies_io PUBLIC sb_firmware PRIVATE nlohmann_json::nlohmann_json)

  # superball-poolgen: pool file -> C++ table.
  add_executable(superball-poolgen generator/main.cpp generator/emit_table.cpp generator/c_string.cpp)
  superball_defaults(superball-poolgen)
  target_link_libraries(superball-poolgen PRIVATE sb_policies_io nlohmann_json::nlohmann_json
                                                  CLI11::CLI11)

  # superball-seedpool: the hand-written seed pool, derived from the canonical geometry.
  add_executable(superball-seedpool tools/make_seed_pool.cpp)
  superball_defaults(superball-seedpool)
  target_link_libraries(superball-seedpool PRIVATE sb_policies_io nlohmann_json::nlohmann_json
                                                   CLI11::CLI11)
endif()

# The built-in pool: SUPERBALL_POOL_FILE compiled into a constant table (policies/generated_pool.hpp).
# A cross build cannot run the tool it compiles: it uses its host build's (or SUPERBALL_POOLGEN).
set(SUPERBALL_POOLGEN "" CACHE FILEPATH "Host superball-poolgen to use instead of building one")
if(SUPERBALL_POOLGEN)
  set(_poolgen ${SUPERBALL_POOLGEN})
elseif(_host_only)
  set(_poolgen superball-poolgen)
else()
  set(_poolgen ${SUPERBALL_HOST_POOLGEN})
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
  DEPENDS ${_poolgen} ${SUPERBALL_POOL_FILE_ABS} ${_host_tools_target}
  COMMENT "Generating the built-in pool table from ${_pool_label}"
  VERBATIM)

# Embedded-safe: a constant table; it needs only the fw::Pool type (header-only parts).
add_library(sb_builtin_pool STATIC ${_generated_dir}/builtin_pool.cpp generated_pool.hpp)
superball_embedded_defaults(sb_builtin_pool)
target_include_directories(sb_builtin_pool PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sb_builtin_pool PUBLIC sb_topology)
# For tests that compare the compiled table with its file: $<TARGET_PROPERTY:...,SUPERBALL_POOL_FILE>.
set_target_properties(sb_builtin_pool PROPERTIES SUPERBALL_POOL_FILE ${SUPERBALL_POOL_FILE_ABS})

# A board without an OS verifies no signatures (no hal::SignatureVerifier backend): no key table.
if(SUPERBALL_BARE_METAL)
  return()
endif()

# ---- signed pools ---------------------------------------------------------------------------
if(_host_only)
  # Signing on the host (libsodium): key files, signed pool records, key-rotation records.
  add_library(sb_pool_signing STATIC pool_signing.cpp)
  superball_defaults(sb_pool_signing)
  target_link_libraries(sb_pool_signing PUBLIC sb_policies_io PRIVATE PkgConfig::SODIUM)

  add_executable(superball-testkey tools/make_test_key.cpp)
  superball_defaults(superball-testkey)
  target_link_libraries(superball-testkey PRIVATE sb_pool_signing)

  add_executable(superball-keytable generator/key_main.cpp generator/c_string.cpp)
  superball_defaults(superball-keytable)
  target_link_libraries(superball-keytable PRIVATE sb_pool_signing CLI11::CLI11)
  set(_testkey superball-testkey)
  set(_keytable superball-keytable)
else()
  set(_testkey ${SUPERBALL_HOST_TESTKEY})
  set(_keytable ${SUPERBALL_HOST_KEYTABLE})
endif()

# A key pair for the tests, made once per build directory (no key is ever committed). Its command
# does not depend on the generator's file, so rebuilding the generator keeps the key.
set(_test_key_dir ${CMAKE_CURRENT_BINARY_DIR}/test-key)
add_custom_command(
  OUTPUT ${_test_key_dir}/public.key ${_test_key_dir}/secret.key
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${_test_key_dir}
  COMMAND ${_testkey} ${_test_key_dir}
  DEPENDS ${_host_tools_target}
  COMMENT "Generating the build's test key pair (tests only; not a robot's key)"
  VERBATIM)
add_custom_target(superball_test_key DEPENDS ${_test_key_dir}/public.key)

# The robot's public key, compiled in like the pool table (policies/generated_key.hpp).
if(SUPERBALL_ROBOT_PUBLIC_KEY)
  cmake_path(ABSOLUTE_PATH SUPERBALL_ROBOT_PUBLIC_KEY BASE_DIRECTORY ${PROJECT_SOURCE_DIR}
             NORMALIZE OUTPUT_VARIABLE _robot_key)
  if(NOT EXISTS ${_robot_key})
    message(FATAL_ERROR "SUPERBALL_ROBOT_PUBLIC_KEY ${_robot_key} does not exist")
  endif()
  set(_robot_key_label ${_robot_key})
  set(_test_key_flag "")
else()
  set(_robot_key ${_test_key_dir}/public.key)
  set(_robot_key_label "build-time test key")
  # Marked in the image: its --version, the package manifest, and `superball flash` refuses it.
  set(_test_key_flag --test-key)
  message(STATUS "strut-fw trusts this build's test key; set SUPERBALL_ROBOT_PUBLIC_KEY for a robot")
endif()
add_custom_command(
  OUTPUT ${_generated_dir}/robot_key.cpp
  COMMAND ${_keytable} --key ${_robot_key} --out ${_generated_dir}
          --source-label ${_robot_key_label} ${_test_key_flag}
  DEPENDS ${_keytable} ${_robot_key} ${_host_tools_target}
  COMMENT "Generating the robot public key table from ${_robot_key_label}"
  VERBATIM)
add_library(sb_robot_key STATIC ${_generated_dir}/robot_key.cpp generated_key.hpp)
superball_embedded_defaults(sb_robot_key)
target_include_directories(sb_robot_key PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sb_robot_key PUBLIC sb_hal)
# For tests that sign with the key strut-fw trusts: $<TARGET_PROPERTY:sb_robot_key,...>.
set_target_properties(sb_robot_key PROPERTIES SUPERBALL_TEST_KEY_DIR ${_test_key_dir}
                                              SUPERBALL_ROBOT_PUBLIC_KEY ${_robot_key})
