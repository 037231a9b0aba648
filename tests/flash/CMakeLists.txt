# `superball flash` end to end (tests/flash/test_flash.sh): a real OpenSSH server on loopback,
# boards as directories with a stand-in systemctl. On the host (no CAN): every case but the bus
# check, the release started as `strut-fw --version` plus a placeholder process. The board
# package itself is checked by package_deb_<arch> (cmake/Packaging.cmake).
# Not yet a ctest: the same script inside tools/vcan-sandbox (strut-fw on vcan0, --bus verified),
# because OpenSSH's session child dies on a signal under the sandbox's user-mode-linux kernel.
if(CMAKE_CROSSCOMPILING OR NOT TARGET superball-protocol-gen)
  return()
endif()
add_test(NAME flash.loopback
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_flash.sh ${PROJECT_BINARY_DIR}
                 $<TARGET_FILE:superball-protocol-gen>)
set_tests_properties(flash.loopback PROPERTIES LABELS flash RUN_SERIAL TRUE TIMEOUT 300)
