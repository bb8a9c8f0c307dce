# exporters/: the per-view data of illustrate/ written for the real renderers (POV-Ray now;
# Blender and SVG/PDF with their issues), and the process runner that drives them. Depends on
# illustrate only.
add_library(fabrica_exporters
  src/pov.cpp
  src/process.cpp
)
add_library(fabrica::exporters ALIAS fabrica_exporters)
target_include_directories(fabrica_exporters PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fabrica_exporters PUBLIC fabrica::illustrate)
fabrica_module(fabrica_exporters)
