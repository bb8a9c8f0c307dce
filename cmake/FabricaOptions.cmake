# Compile options every Fabrica target takes, set through a target, never by
# rewriting global flag strings.
add_library(fabrica_options INTERFACE)
add_library(fabrica::options ALIAS fabrica_options)
target_compile_options(fabrica_options INTERFACE -Wall -Wextra)
if(FABRICA_SANITIZE)
  target_compile_options(fabrica_options INTERFACE
    -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(fabrica_options INTERFACE -fsanitize=address,undefined)
endif()

# Warnings in third-party headers (ITK, GLM) are not ours to fix.
function(fabrica_module target)
  target_link_libraries(${target} PRIVATE fabrica::options)
endfunction()
