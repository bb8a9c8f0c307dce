# glrender/: OpenGL drawing of illustrate/'s per-view data. Links GL (through libepoxy),
# EGL, libpng and OpenEXR; nothing but illustrate from Fabrica.
find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
find_package(PNG REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)
add_library(fabrica_glrender
  src/exr.cpp
  src/offscreen.cpp
  src/png.cpp
)
add_library(fabrica::glrender ALIAS fabrica_glrender)
target_include_directories(fabrica_glrender PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fabrica_glrender PUBLIC fabrica::illustrate PRIVATE PkgConfig::EPOXY PkgConfig::EGL PNG::PNG OpenEXR::OpenEXR)
fabrica_module(fabrica_glrender)
