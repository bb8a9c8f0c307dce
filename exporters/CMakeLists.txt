# exporters/: the per-view data of illustrate/ written for the real renderers (POV-Ray, Blender)
# and as vector illustrations (SVG, PDF through cairo), and the process runner that drives the
# renderers. Depends on illustrate only.

find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
find_package(LibXml2 REQUIRED)

add_library(fabrica_exporters
  src/blender.cpp
  src/pov.cpp
  src/process.cpp
  src/vector.cpp
)
add_library(fabrica::exporters ALIAS fabrica_exporters)
target_include_directories(fabrica_exporters PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fabrica_exporters PUBLIC fabrica::illustrate
  PRIVATE nlohmann_json::nlohmann_json PkgConfig::CAIRO LibXml2::LibXml2)
target_compile_definitions(fabrica_exporters PRIVATE
  FABRICA_BLENDER_ADDON_SOURCE="${CMAKE_CURRENT_SOURCE_DIR}/blender")
fabrica_module(fabrica_exporters)

# The Blender add-on: copied beside the program (build/blender/fabrica_blender/, where
# `fabrica export blender --render` finds it) and packed as build/fabrica_blender.zip, the file
# Blender's Preferences > Add-ons > Install takes.
set(addon_files __init__.py importer.py render.py)
set(addon_src ${CMAKE_CURRENT_SOURCE_DIR}/blender/fabrica_blender)
set(addon_dir ${CMAKE_BINARY_DIR}/blender)
set(addon_zip ${CMAKE_BINARY_DIR}/fabrica_blender.zip)
list(TRANSFORM addon_files PREPEND ${addon_src}/ OUTPUT_VARIABLE addon_inputs)
set(addon_members ${addon_files})
list(TRANSFORM addon_members PREPEND fabrica_blender/)
add_custom_command(
  OUTPUT ${addon_zip}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${addon_dir}/fabrica_blender
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${addon_inputs} ${addon_dir}/fabrica_blender/
  COMMAND ${CMAKE_COMMAND} -E chdir ${addon_dir}
          ${CMAKE_COMMAND} -E tar cf ${addon_zip} --format=zip ${addon_members}
  DEPENDS ${addon_inputs}
  COMMENT "Packing the Blender add-on (fabrica_blender.zip)"
  VERBATIM)
add_custom_target(fabrica_blender_addon ALL DEPENDS ${addon_zip})
