# Compile options every Fabrica target takes, set through a target, never by
# rewriting global flag strings.
add_library(fabrica_options INTERFACE)
add_library(fabrica::options ALIAS fabrica_options)
target_compile_options(fabrica_options INTERFACE -Wall -Wextra)
# GCC 12's -Wrestrict misfires inside std::string concatenation at -O2 (GCC bug 105329):
# it reports overlaps of 2^63 bytes in libstdc++'s own code.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(fabrica_options INTERFACE -Wno-restrict)
endif()
if(FABRICA_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "FABRICA_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Coverage for libFuzzer and the sanitizers over Fabrica's own code; each fuzz target links
  # -fsanitize=fuzzer (tests/fuzz/).
  target_compile_options(fabrica_options INTERFACE
    -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(fabrica_options INTERFACE -fsanitize=address,undefined)
elseif(FABRICA_SANITIZE)
  target_compile_options(fabrica_options INTERFACE
    -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(fabrica_options INTERFACE -fsanitize=address,undefined)
endif()

# Warnings in third-party headers (ITK, GLM) are not ours to fix.
function(fabrica_module target)
  target_link_libraries(${target} PRIVATE fabrica::options)
endfunction()
