# ctest: regenerates docs/protocol.md, docs/superball.dbc and docs/drive_bus.dbc into a scratch directory and fails
# when the committed files differ, so a change to the CAN table cannot leave them stale.
#   cmake -DGEN=<superball-protocol-gen> -DSOURCE_DIR=<repo> -DWORK_DIR=<scratch> -P this-file
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
execute_process(
  COMMAND "${GEN}" generate --doc "${WORK_DIR}/protocol.md" --dbc "${WORK_DIR}/superball.dbc"
          --drive-dbc "${WORK_DIR}/drive_bus.dbc"
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "superball-protocol-gen failed (${rc})")
endif()
set(stale "")
foreach(name protocol.md superball.dbc drive_bus.dbc)
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files "${WORK_DIR}/${name}"
                          "${SOURCE_DIR}/docs/${name}" RESULT_VARIABLE differs)
  if(NOT differs EQUAL 0)
    list(APPEND stale "docs/${name}")
    find_program(DIFF diff)
    if(DIFF)
      execute_process(COMMAND ${DIFF} -u "${SOURCE_DIR}/docs/${name}" "${WORK_DIR}/${name}")
    endif()
  endif()
endforeach()
if(stale)
  message(FATAL_ERROR "stale generated file(s): ${stale}. Regenerate with "
                      "`cmake --build <build dir> --target protocol-docs` and commit them.")
endif()
