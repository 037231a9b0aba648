# Warnings, sanitizers and include roots shared by every target of the project.
# Headers are included by their path from the repository root ("firmware/topology/nodes.hpp"),
# so a file's include line says which layer it comes from.
function(superball_defaults target)
  target_compile_features(${target} PUBLIC cxx_std_20)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                           -Wno-sign-conversion)
  if(SUPERBALL_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(SUPERBALL_SANITIZE)
    list(JOIN SUPERBALL_SANITIZE "," _san)
    target_compile_options(${target} PUBLIC -fsanitize=${_san} -fno-omit-frame-pointer
                                            -fno-sanitize-recover=all)
    target_link_options(${target} PUBLIC -fsanitize=${_san})
  endif()
  if(SUPERBALL_FUZZ)
    # libFuzzer's coverage in every target, so the fuzzers (tests/fuzz) see the code they drive.
    target_compile_options(${target} PUBLIC -fsanitize=fuzzer-no-link)
  endif()
endfunction()

# Embedded code: no exceptions, no RTTI. Heap use is checked by a test, not by a flag.
function(superball_embedded_defaults target)
  superball_defaults(${target})
  target_compile_options(${target} PRIVATE -fno-exceptions -fno-rtti)
endfunction()
