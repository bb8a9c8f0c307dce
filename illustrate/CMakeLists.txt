# illustrate/: the core. Plain C++, GLM and toml++ (scene files, in src/scene.cpp only): no
# OpenGL, ITK, CGAL or OpenMesh.
add_library(fabrica_illustrate
  src/camera.cpp
  src/composition.cpp
  src/contours.cpp
  src/disks.cpp
  src/errors.cpp
  src/files.cpp
  src/frame.cpp
  src/interrupt.cpp
  src/limits.cpp
  src/mesh.cpp
  src/point_set.cpp
  src/polygons.cpp
  src/ply.cpp
  src/scene.cpp
  src/shading.cpp
  src/strings.cpp
)
add_library(fabrica::illustrate ALIAS fabrica_illustrate)
target_include_directories(fabrica_illustrate PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(tomlplusplus REQUIRED)
target_link_libraries(fabrica_illustrate PUBLIC glm::glm PRIVATE tomlplusplus::tomlplusplus Threads::Threads)
fabrica_module(fabrica_illustrate)
