# ctest: runs a command and checks its exit status and that its standard error is exactly one line
# containing EXPECT_TEXT.
#   cmake -DCMD="prog;arg;..." -DEXPECT_RC=2 -DEXPECT_TEXT=... -P this-file
execute_process(COMMAND ${CMD} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err
                TIMEOUT 20)
if(NOT rc STREQUAL "${EXPECT_RC}")
  message(FATAL_ERROR "exit status ${rc}, expected ${EXPECT_RC}; stderr:\n${err}")
endif()
string(REGEX REPLACE "\n$" "" line "${err}")
if(line MATCHES "\n" OR line STREQUAL "")
  message(FATAL_ERROR "expected exactly one line on stderr, got:\n${err}")
endif()
string(FIND "${line}" "${EXPECT_TEXT}" at)
if(at EQUAL -1)
  message(FATAL_ERROR "stderr does not say '${EXPECT_TEXT}':\n${err}")
endif()
message(STATUS "ok: ${line}")
