# `superball flash` end to end (tests/flash/test_flash.sh): a real OpenSSH server on loopback,
# boards as directories with a stand-in systemctl. The board package itself is checked by
# package_deb_<arch> (cmake/Packaging.cmake).
#   flash.loopback  on the host (no CAN): refusals, interrupted copy, a killed run, a release
#                   that does not start (rolled back), normal flash, re-flash, a user's ssh
#                   master, no socket for ours, six boards, --all stopping
#   vcan.flash      inside tools/vcan-sandbox: strut-fw on vcan0, flashes verified with --bus, a
#                   release that never reports rolled back, re-flash, six boards each verified
#                   by its strut's frames (~130 s in all)
if(CMAKE_CROSSCOMPILING OR NOT TARGET superball-protocol-gen)
  return()
endif()
add_test(NAME flash.loopback
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_flash.sh ${PROJECT_BINARY_DIR}
                 $<TARGET_FILE:superball-protocol-gen>)
set_tests_properties(flash.loopback PROPERTIES LABELS flash RUN_SERIAL TRUE TIMEOUT 300)
add_test(NAME vcan.flash
         COMMAND ${PROJECT_SOURCE_DIR}/tools/vcan-sandbox --timeout ${SUPERBALL_VCAN_TIMEOUT_S}
                 -- ${CMAKE_CURRENT_SOURCE_DIR}/test_flash.sh ${PROJECT_BINARY_DIR}
                 $<TARGET_FILE:superball-protocol-gen>)
math(EXPR _flash_timeout "${SUPERBALL_VCAN_TIMEOUT_S} + 30")
set_tests_properties(vcan.flash PROPERTIES LABELS vcan RUN_SERIAL TRUE TIMEOUT ${_flash_timeout})
