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
  src/drawer.cpp
  src/exr.cpp
  src/offscreen.cpp
  src/png.cpp
  src/tiling.cpp
  src/window.cpp
)
add_library(fabrica::glrender ALIAS fabrica_glrender)
# The GLSL sources live in shaders/ and are embedded into the library as C++ string constants
# at build time (embed_shaders.cmake writes them into fabrica_shaders.h).
set(FABRICA_SHADERS
  kVertexHead=vertex_head.glsl
  kUnmade=unmade.glsl
  kSrgb=srgb.glsl
  kFragmentHead=fragment_head.glsl
  kVertex=vertex.glsl
  kFragment=fragment.glsl
  kSilhouetteVertex=silhouette_vertex.glsl
  kSilhouetteFragment=silhouette_fragment.glsl
  kFaceVertex=face_vertex.glsl
  kMaskVertex=mask_vertex.glsl
  kMaskFragment=mask_fragment.glsl
  kFaceFragment=face_fragment.glsl
  kEdgeVertex=edge_vertex.glsl
  kEdgeGeometry=edge_geometry.glsl
  kEdgeFragment=edge_fragment.glsl
)
set(shader_files "")
foreach(pair IN LISTS FABRICA_SHADERS)
  string(REGEX REPLACE "^[^=]*=" "" file "${pair}")
  list(APPEND shader_files "${CMAKE_CURRENT_SOURCE_DIR}/shaders/${file}")
endforeach()
list(JOIN FABRICA_SHADERS "|" shader_pairs)
set(shaders_header "${CMAKE_CURRENT_BINARY_DIR}/generated/fabrica_shaders.h")
add_custom_command(OUTPUT "${shaders_header}"
  COMMAND ${CMAKE_COMMAND} "-DOUT=${shaders_header}" "-DDIR=${CMAKE_CURRENT_SOURCE_DIR}/shaders"
    "-DSHADERS=${shader_pairs}" -P "${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake"
  DEPENDS ${shader_files} "${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake"
  COMMENT "Embedding glrender's shaders" VERBATIM)
target_sources(fabrica_glrender PRIVATE "${shaders_header}")
target_include_directories(fabrica_glrender PRIVATE "${CMAKE_CURRENT_BINARY_DIR}/generated")
target_include_directories(fabrica_glrender PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fabrica_glrender PUBLIC fabrica::illustrate PRIVATE PkgConfig::EPOXY PkgConfig::EGL PkgConfig::GLFW PkgConfig::IMGUI
  ${CMAKE_DL_LIBS} PNG::PNG OpenEXR::OpenEXR)
fabrica_module(fabrica_glrender)
