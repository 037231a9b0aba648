# three.js for the replay page (tools/replay): the npm package pinned in package.json and
# package-lock.json, installed into node_modules/ by `npm ci` (tools/lib/deps.sh, the README's
# install step). Nothing of it is committed; here each file the page inlines is checked against
# its SHA-256 (of the version the lock file pins) and copied into the build, so a page never carries a file other than the pinned one.
file(READ "${PROJECT_SOURCE_DIR}/package-lock.json" _three_lock)
string(JSON SUPERBALL_THREE_VERSION GET "${_three_lock}" packages node_modules/three version)
set_property(DIRECTORY "${PROJECT_SOURCE_DIR}" APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             "${PROJECT_SOURCE_DIR}/package-lock.json")
set(SUPERBALL_THREE_DIR "${PROJECT_SOURCE_DIR}/node_modules/three" CACHE PATH
    "The installed npm package three (npm ci in the source root)")
set(_three_files
  "build/three.core.js=613e370f76638fdef83926642bf256dc9615684922de1ce1f63a8583e5d78578"
  "build/three.module.js=104f56145899722094556490d787aae0617cc2fc3382f31df02d724ea1aee341"
  "examples/jsm/controls/OrbitControls.js=e7fca2fe9e7670a828af9b28084669a5909445b7f36f1f26cee9bf8f2961c32c"
)
set(SUPERBALL_THREE_BUILD_DIR "${PROJECT_BINARY_DIR}/replay/three")
file(MAKE_DIRECTORY "${SUPERBALL_THREE_BUILD_DIR}")
foreach(entry IN LISTS _three_files)
  string(REPLACE "=" ";" entry "${entry}")
  list(GET entry 0 rel)
  list(GET entry 1 want)
  set(src "${SUPERBALL_THREE_DIR}/${rel}")
  if(NOT EXISTS "${src}")
    message(FATAL_ERROR "three.js ${SUPERBALL_THREE_VERSION} is not installed (${src} missing): "
                        "run `npm ci` in ${PROJECT_SOURCE_DIR} (tools/superball does it)")
  endif()
  file(SHA256 "${src}" got)
  if(NOT got STREQUAL want)
    message(FATAL_ERROR "${src}: SHA-256 ${got}, expected ${want} (three ${SUPERBALL_THREE_VERSION}"
                        " from package-lock.json): run `npm ci` in ${PROJECT_SOURCE_DIR}")
  endif()
  # Re-run the check when the installed file changes.
  set_property(DIRECTORY "${PROJECT_SOURCE_DIR}" APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${src}")
  get_filename_component(name "${rel}" NAME)
  configure_file("${src}" "${SUPERBALL_THREE_BUILD_DIR}/${name}" COPYONLY)
endforeach()
