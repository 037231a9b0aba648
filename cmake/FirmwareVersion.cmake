# The firmware version of a build, from git at build time (every build re-reads it, and the
# generated source only changes, so only relinks, when the commit or the dirty state does).
#   superball_firmware_version_library(NAME): a static library defining what
#   firmware/app/version_info.hpp declares.
execute_process(COMMAND ${CMAKE_CXX_COMPILER} -dumpmachine OUTPUT_VARIABLE SUPERBALL_TARGET_TRIPLE
                OUTPUT_STRIP_TRAILING_WHITESPACE)

function(superball_firmware_version_library name)
  set(_out ${CMAKE_CURRENT_BINARY_DIR}/generated/firmware_version.cpp)
  add_custom_target(${name}_gen
    BYPRODUCTS ${_out}
    COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${_out}
            -DPROJECT_VERSION=${PROJECT_VERSION} -DTARGET_TRIPLE=${SUPERBALL_TARGET_TRIPLE}
            -P ${PROJECT_SOURCE_DIR}/cmake/write_firmware_version.cmake
    COMMENT "Reading the firmware version from git"
    VERBATIM)
  add_library(${name} STATIC ${_out})
  add_dependencies(${name} ${name}_gen)
  superball_embedded_defaults(${name})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
endfunction()
