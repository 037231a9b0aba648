# The strut board's Debian package (CPack DEB), one per architecture the build targets:
#   /usr/bin/strut-fw                          stripped; its SHA-256 is in the manifest
#   /lib/systemd/system/strut-fw@.service      one instance per strut id
#   /etc/superball/strut.conf                  the board's settings (a conffile)
#   /usr/share/superball/strut-fw.manifest     firmware version, target, pool, signer, robot key
#                                              (robot_test_key: yes for the build's test key),
#                                              SHA-256
# `cmake --build B --target package` (or cpack in B) writes B/strut-fw_<version>_<arch>.deb.
# Included by the top-level CMakeLists.txt wherever strut-fw is built.
include_guard(GLOBAL)

set(_triple "${SUPERBALL_TARGET_TRIPLE}")
if(_triple MATCHES "^aarch64-")
  set(SUPERBALL_DEB_ARCH arm64)
elseif(_triple MATCHES "^arm-.*gnueabihf$")
  set(SUPERBALL_DEB_ARCH armhf)
elseif(_triple MATCHES "^x86_64-")
  set(SUPERBALL_DEB_ARCH amd64)
else()
  message(STATUS "Packaging: no Debian architecture for ${_triple}; no package")
  return()
endif()

set(_pkg_dir ${CMAKE_BINARY_DIR}/packaging)
set(_run "")
if(CMAKE_CROSSCOMPILING_EMULATOR)
  string(REPLACE ";" "|" _run "${CMAKE_CROSSCOMPILING_EMULATOR}")
endif()
add_custom_command(
  OUTPUT ${_pkg_dir}/strut-fw ${_pkg_dir}/strut-fw.manifest ${_pkg_dir}/changelog.gz
         ${_pkg_dir}/cpack-version.cmake
  COMMAND ${CMAKE_COMMAND} -DBINARY=$<TARGET_FILE:strut-fw> "-DEMULATOR=${_run}"
          -DSTRIP=${CMAKE_STRIP} -DDEB_ARCH=${SUPERBALL_DEB_ARCH} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DOUT_DIR=${_pkg_dir} -P ${PROJECT_SOURCE_DIR}/cmake/write_strut_manifest.cmake
  DEPENDS strut-fw ${PROJECT_SOURCE_DIR}/cmake/write_strut_manifest.cmake
  COMMENT "strut-fw package payload: stripped binary and manifest"
  VERBATIM)
add_custom_target(strut_fw_package_payload ALL
                  DEPENDS ${_pkg_dir}/strut-fw.manifest ${_pkg_dir}/changelog.gz)

set(_c strut-fw)
install(PROGRAMS ${_pkg_dir}/strut-fw DESTINATION usr/bin COMPONENT ${_c})
install(FILES ${PROJECT_SOURCE_DIR}/packaging/strut-fw@.service
        DESTINATION lib/systemd/system COMPONENT ${_c})
install(FILES ${PROJECT_SOURCE_DIR}/packaging/strut.conf DESTINATION etc/superball COMPONENT ${_c})
install(FILES ${_pkg_dir}/strut-fw.manifest DESTINATION usr/share/superball COMPONENT ${_c})
install(FILES ${PROJECT_SOURCE_DIR}/packaging/copyright ${_pkg_dir}/changelog.gz
        DESTINATION usr/share/doc/strut-fw COMPONENT ${_c})

set(CPACK_GENERATOR DEB)
set(CPACK_COMPONENTS_ALL ${_c})
set(CPACK_DEB_COMPONENT_INSTALL OFF)
set(CPACK_PACKAGE_NAME strut-fw)
set(CPACK_PACKAGING_INSTALL_PREFIX /)
set(CPACK_SET_DESTDIR OFF)
set(CPACK_PACKAGE_VENDOR "SUPERball strut firmware project")
set(CPACK_PACKAGE_CONTACT "SUPERball strut firmware project <superball@example.org>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "SUPERball strut board firmware")
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
    "strut-fw runs one strut of the SUPERball tensegrity robot on a CAN bus,\nwith its policy pool compiled in, as the systemd unit strut-fw@<strut id>.")
set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE ${SUPERBALL_DEB_ARCH})
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
# What strut-fw links (libc, libm, libstdc++, libsodium), as Debian 12 ships them for every
# architecture: dpkg-shlibdeps cannot read a cross build's libstdc++ (not a dpkg package there).
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS OFF)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libc6 (>= 2.34), libstdc++6 (>= 12), libsodium23 (>= 1.0.18)")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA ${PROJECT_SOURCE_DIR}/packaging/conffiles)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_STRIP_FILES OFF)  # stripped already, before hashing (write_strut_manifest.cmake)
set(CPACK_PACKAGE_DIRECTORY ${CMAKE_BINARY_DIR})
# The version is the firmware's, from git at build time: read when cpack runs.
set(CPACK_PROJECT_CONFIG_FILE ${_pkg_dir}/cpack-version.cmake)
include(CPack)

if(BUILD_TESTING OR NOT DEFINED BUILD_TESTING)
  # What the manifest must say of the key (policies/CMakeLists.txt: empty means the test key).
  if(SUPERBALL_ROBOT_PUBLIC_KEY)
    set(_test_key no)
  else()
    set(_test_key yes)
  endif()
  add_test(NAME package_deb_${SUPERBALL_DEB_ARCH}
           COMMAND ${PROJECT_SOURCE_DIR}/tests/flash/check_package.sh ${CMAKE_BINARY_DIR}
                   ${SUPERBALL_DEB_ARCH} ${_test_key})
  set_tests_properties(package_deb_${SUPERBALL_DEB_ARCH} PROPERTIES TIMEOUT 120 LABELS package)
endif()
