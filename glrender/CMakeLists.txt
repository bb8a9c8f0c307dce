# glrender/: OpenGL drawing of illustrate/'s per-view data, offscreen and in a window. Links GL
# (through libepoxy), EGL, GLFW, Dear ImGui, libpng and OpenEXR; nothing but illustrate from Fabrica.
find_package(PkgConfig REQUIRED)
# GLOBAL: bench/compute_splat.cpp links them too.
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET GLOBAL epoxy)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET GLOBAL egl)
# The window: GLFW (Debian's libglfw3-dev) and Dear ImGui with its GLFW and OpenGL 3 backends
# (libimgui-dev, a static library), in src/window.cpp only.
pkg_check_modules(GLFW REQUIRED IMPORTED_TARGET glfw3)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
find_package(PNG REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)
add_library(fabrica_glrender
  src/exr.cpp
  src/offscreen.cpp
  src/png.cpp
  src/window.cpp
)
add_library(fabrica::glrender ALIAS fabrica_glrender)
target_include_directories(fabrica_glrender PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fabrica_glrender PUBLIC fabrica::illustrate PRIVATE PkgConfig::EPOXY PkgConfig::EGL PkgConfig::GLFW PkgConfig::IMGUI
  ${CMAKE_DL_LIBS} PNG::PNG OpenEXR::OpenEXR)
fabrica_module(fabrica_glrender)
