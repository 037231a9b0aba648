cmake_minimum_required(VERSION 3.25)
project(superball VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(SUPERBALL_WERROR "Treat warnings as errors (the ci preset turns it on)" OFF)
set(SUPERBALL_SANITIZE "" CACHE STRING "Sanitizers to enable, e.g. address;undefined")
option(SUPERBALL_FUZZ "libFuzzer targets (tests/fuzz) and coverage in every target (clang; the fuzz preset)" OFF)
set(SUPERBALL_POOL_FILE "${CMAKE_SOURCE_DIR}/policies/pools/default.json"
    CACHE FILEPATH "Policy pool compiled into strut-fw as generated tables")
set(SUPERBALL_ROBOT_PUBLIC_KEY ""
    CACHE FILEPATH "Public key file (superball keys generate) strut-fw trusts; empty: the build's test key")

# Parts of the tree: everything (the default, host only), or one of the cross builds' parts.
option(SUPERBALL_FIRMWARE_ONLY
       "Only firmware/, its hal backends and their tests (the arm64 and armhf presets)" OFF)
option(SUPERBALL_HOST_TOOLS_ONLY "Only the generators a cross build runs (cmake/HostTools.cmake)" OFF)
# A toolchain without an OS (cmake/toolchains/arm-none-eabi-cortex-m4.cmake): the portable core,
# on hal interfaces only, and a bare-metal image of it.
if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  set(SUPERBALL_BARE_METAL ON)
else()
  set(SUPERBALL_BARE_METAL OFF)
endif()

include(cmake/ProjectDefaults.cmake)
include(cmake/FirmwareVersion.cmake)

if(SUPERBALL_BARE_METAL)
  set(CMAKE_POSITION_INDEPENDENT_CODE OFF)  # one image at fixed addresses
  include(cmake/HostTools.cmake)
  add_subdirectory(hal)
  add_subdirectory(firmware)
  add_subdirectory(policies)
  return()
endif()

find_package(PkgConfig REQUIRED)
if(SUPERBALL_HOST_TOOLS_ONLY)
  pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET GLOBAL libsodium)
  find_package(nlohmann_json 3.10 REQUIRED)
  find_package(CLI11 CONFIG QUIET)
  add_subdirectory(hal)
  add_subdirectory(firmware)
  add_subdirectory(policies)
  return()
endif()
if(SUPERBALL_FIRMWARE_ONLY)
  # The target's libsodium (multiarch libsodium-dev:<arch>) for hal/linux's verifier.
  pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET GLOBAL libsodium)
  find_package(Threads REQUIRED)
  if(CMAKE_CROSSCOMPILING)
    include(cmake/HostTools.cmake)
    include(cmake/CrossGTest.cmake)
  else()
    find_package(GTest REQUIRED)
  endif()
  enable_testing()
  add_subdirectory(hal)
  add_subdirectory(firmware)
  add_subdirectory(policies)
  add_subdirectory(tests)
  include(cmake/Packaging.cmake)
  return()
endif()

pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
# Ed25519 for signed pools: the hal/linux verifier and the host's signing tools (never sb_firmware).
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET GLOBAL libsodium)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 CONFIG QUIET)
find_package(Threads REQUIRED)
find_package(GTest REQUIRED)

enable_testing()

add_subdirectory(hal)
add_subdirectory(firmware)
add_subdirectory(policies)
add_subdirectory(sim_hal)
add_subdirectory(tools)
add_subdirectory(tests)
if(SUPERBALL_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
include(cmake/Packaging.cmake)
