# The strut application. Depends on hal interfaces only; never on Bullet or host libraries.
add_library(sb_topology INTERFACE)
target_include_directories(sb_topology INTERFACE ${PROJECT_SOURCE_DIR})
target_compile_features(sb_topology INTERFACE cxx_std_20)
