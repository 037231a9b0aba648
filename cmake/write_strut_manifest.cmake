# cmake -DBINARY= -DEMULATOR= -DSTRIP= -DDEB_ARCH= -DSOURCE_DIR= -DOUT_DIR= -P write_strut_manifest.cmake
# The package's payload that depends on the built strut-fw: the stripped binary the package holds,
# its manifest (what `strut-fw --version` says, and the SHA-256 of that very binary), the Debian
# changelog, and the version CPack names the package with (cmake/Packaging.cmake).
# EMULATOR: how to run a cross-built binary here ('|'-separated, empty for a native one).
string(REPLACE "|" ";" _run "${EMULATOR}")
execute_process(COMMAND ${_run} ${BINARY} --version OUTPUT_VARIABLE _banner RESULT_VARIABLE _rc)
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR "strut-fw --version failed (${_rc}): ${BINARY}")
endif()

function(_banner_field regex out)
  string(REGEX MATCH "${regex}" _m "${_banner}")
  if(NOT _m)
    message(FATAL_ERROR "strut-fw --version lacks '${regex}':\n${_banner}")
  endif()
  set(${out} "${CMAKE_MATCH_1}" PARENT_SCOPE)
endfunction()
_banner_field("strut-fw ([^\n]+)" _version)
_banner_field("commit: ([^\n]+)" _commit)
_banner_field("bus firmware_version: (0x[0-9a-f]+)" _bus_version)
_banner_field("target: ([^\n]+)" _target)
_banner_field("pool: version ([0-9]+)" _pool_version)
_banner_field("pool: version [0-9]+, crc32 (0x[0-9a-f]+)" _pool_crc32)
_banner_field("pool signed: ([^\n]+)" _signed)
if(_signed MATCHES "^yes, key id (.+)$")
  set(_signer "${CMAKE_MATCH_1}")
else()
  set(_signer "none")
endif()
# The key the image trusts; `superball flash` refuses a test-key package without --allow-test-key.
_banner_field("robot key: ([^\n]+)" _robot_key)
string(REGEX MATCH "key id ([0-9a-f]+)" _m "${_robot_key}")
set(_robot_key_id "${CMAKE_MATCH_1}")
if(_robot_key_id STREQUAL "")
  message(FATAL_ERROR "strut-fw --version names no robot key id: '${_robot_key}'")
endif()
if(_robot_key MATCHES "^TEST KEY")
  set(_test_key yes)
else()
  set(_test_key no)
endif()

file(MAKE_DIRECTORY ${OUT_DIR})
execute_process(COMMAND ${STRIP} --strip-unneeded -o ${OUT_DIR}/strut-fw ${BINARY}
                RESULT_VARIABLE _rc)
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR "${STRIP} failed on ${BINARY}")
endif()
file(SHA256 ${OUT_DIR}/strut-fw _sha)

# One "key: value" line each; tools/flash reads it back from the package.
file(WRITE ${OUT_DIR}/strut-fw.manifest
"package: strut-fw
firmware_version: ${_version}
commit: ${_commit}
bus_firmware_version: ${_bus_version}
target: ${_target}
architecture: ${DEB_ARCH}
pool_version: ${_pool_version}
pool_crc32: ${_pool_crc32}
pool_signer: ${_signer}
robot_key_id: ${_robot_key_id}
robot_test_key: ${_test_key}
binary: usr/bin/strut-fw
binary_sha256: ${_sha}
")

# The changelog Debian policy asks for; dated by the commit, so a rebuild gives the same bytes.
execute_process(COMMAND git -C ${SOURCE_DIR} show -s --format=%aD HEAD OUTPUT_VARIABLE _date
                OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(_date STREQUAL "")
  set(_date "Thu, 01 Jan 1970 00:00:00 +0000")
endif()
file(WRITE ${OUT_DIR}/changelog
"strut-fw (${_version}) unstable; urgency=medium

  * Firmware ${_version} for ${_target},
    commit ${_commit},
    built-in pool version ${_pool_version} (crc32 ${_pool_crc32}).

 -- SUPERball strut firmware project <superball@example.org>  ${_date}
")
execute_process(COMMAND gzip -n -9 -f ${OUT_DIR}/changelog)
file(WRITE ${OUT_DIR}/cpack-version.cmake "set(CPACK_PACKAGE_VERSION \"${_version}\")\n")
