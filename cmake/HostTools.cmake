# The generators a cross or bare-metal build runs at build time (pool table, robot key table, the
# build's test key) cannot be cross-compiled: they are built natively from this same source tree
# into <build>/host-tools (SUPERBALL_HOST_TOOLS_ONLY: no Bullet, no tests), once per build
# directory and incrementally after that.
include(ExternalProject)

set(SUPERBALL_HOST_TOOLS_DIR ${PROJECT_BINARY_DIR}/host-tools)
set(SUPERBALL_HOST_POOLGEN ${SUPERBALL_HOST_TOOLS_DIR}/policies/superball-poolgen)
set(SUPERBALL_HOST_KEYTABLE ${SUPERBALL_HOST_TOOLS_DIR}/policies/superball-keytable)
set(SUPERBALL_HOST_TESTKEY ${SUPERBALL_HOST_TOOLS_DIR}/policies/superball-testkey)

# The host compiler: the one on PATH (c++), not the cross one, whatever the environment says.
ExternalProject_Add(superball_host_tools
  SOURCE_DIR ${PROJECT_SOURCE_DIR}
  BINARY_DIR ${SUPERBALL_HOST_TOOLS_DIR}
  CMAKE_GENERATOR Ninja
  CMAKE_ARGS -DCMAKE_BUILD_TYPE=Release -DSUPERBALL_HOST_TOOLS_ONLY=ON
             -DSUPERBALL_WERROR=${SUPERBALL_WERROR} -DCMAKE_CXX_COMPILER=c++ -DCMAKE_C_COMPILER=cc
  BUILD_COMMAND ${CMAKE_COMMAND} --build <BINARY_DIR> --target superball-poolgen
                superball-keytable superball-testkey
  INSTALL_COMMAND ""
  BUILD_ALWAYS ON
  BUILD_BYPRODUCTS ${SUPERBALL_HOST_POOLGEN} ${SUPERBALL_HOST_KEYTABLE} ${SUPERBALL_HOST_TESTKEY}
  USES_TERMINAL_BUILD ON)
