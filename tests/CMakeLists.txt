# One test binary per module, mirroring the source tree.
find_package(GTest REQUIRED)
include(GoogleTest)

set(FABRICA_AAL "/usr/share/mricron/templates/aal.nii.gz" CACHE FILEPATH "AAL atlas from Debian's mricron-data")

add_executable(fabrica_illustrate_tests
  illustrate/camera_test.cpp
  illustrate/composition_test.cpp
  illustrate/contours_test.cpp
  illustrate/disks_test.cpp
  illustrate/files_test.cpp
  illustrate/frame_test.cpp
  illustrate/limits_test.cpp
  illustrate/polygons_test.cpp
  illustrate/ply_test.cpp
  illustrate/point_set_test.cpp
  illustrate/scene_test.cpp
  illustrate/strings_test.cpp
)
target_link_libraries(fabrica_illustrate_tests PRIVATE fabrica::illustrate GTest::gtest_main)
target_compile_definitions(fabrica_illustrate_tests PRIVATE FABRICA_SCENES="${PROJECT_SOURCE_DIR}/scenes")
fabrica_module(fabrica_illustrate_tests)
gtest_discover_tests(fabrica_illustrate_tests DISCOVERY_TIMEOUT 60)

# ITK is the oracle here (erosion, file writing); its headers stay in itk_support.cpp.
find_package(ITK 5.2 REQUIRED COMPONENTS ITKCommon ITKIOImageBase ITKIONIFTI ITKIONRRD ITKIOMeta ITKIOGDCM
  ITKBinaryMathematicalMorphology ITKMathematicalMorphology ITKImageIntensity)
add_executable(fabrica_extract_tests
  extract/itk_support.cpp
  extract/phantoms.cpp
  extract/label_table_test.cpp
  extract/shell_test.cpp
  extract/normals_test.cpp
  extract/volume_io_test.cpp
  extract/aal_test.cpp
  extract/subsample_test.cpp
  extract/mesh_test.cpp
  extract/point_cloud_test.cpp
  extract/inr_test.cpp
  extract/smooth_surface_test.cpp
  extract/nifti_geometry_test.cpp
  extract/mgh_test.cpp
  extract/mask_folder_test.cpp
  extract/dicom_seg_test.cpp
  extract/dicom_seg_writer.cpp
  extract/surface_errors.cpp
  cli/nifti_writer.cpp
)
target_include_directories(fabrica_extract_tests SYSTEM PRIVATE ${ITK_INCLUDE_DIRS})
find_package(ZLIB REQUIRED)  # inr_test.cpp writes and reads gzipped INRIMAGE files itself
# DCMTK's dcmseg writes the DICOM SEG tests' files (extract/dicom_seg_writer.cpp).
find_package(DCMTK REQUIRED CONFIG)
target_link_libraries(fabrica_extract_tests PRIVATE fabrica::extract ${ITK_LIBRARIES} ZLIB::ZLIB
  DCMTK::dcmseg DCMTK::dcmfg DCMTK::dcmiod DCMTK::dcmdata DCMTK::oflog DCMTK::ofstd
  GTest::gtest_main)
# CGAL's demo data (Debian's libcgal-demo) holds anatomical meshes in a tarball: the ones the
# tests use are unpacked into the build tree when it is configured.
set(FABRICA_CGAL_DATA "/usr/share/doc/libcgal-demo/data.tar.gz" CACHE FILEPATH "CGAL's demo data")
set(FABRICA_CGAL_MESHES "${CMAKE_CURRENT_BINARY_DIR}/cgal-data/data/meshes")
set(FABRICA_CGAL_IMAGES "${CMAKE_CURRENT_BINARY_DIR}/cgal-data/data/images")
set(FABRICA_CGAL_POINTS "${CMAKE_CURRENT_BINARY_DIR}/cgal-data/data/points_3")
if(EXISTS "${FABRICA_CGAL_DATA}" AND NOT EXISTS "${FABRICA_CGAL_POINTS}/kitten.xyz")
  file(ARCHIVE_EXTRACT INPUT "${FABRICA_CGAL_DATA}" DESTINATION "${CMAKE_CURRENT_BINARY_DIR}/cgal-data"
    PATTERNS data/meshes/femur.off data/meshes/bones.off data/meshes/head.off
    data/meshes/quint_tris.off data/meshes/cube_poly.off data/images/liver.inr.gz
    data/points_3/kitten.off data/points_3/kitten.xyz)
endif()
target_compile_definitions(fabrica_extract_tests PRIVATE FABRICA_AAL="${FABRICA_AAL}"
  FABRICA_CGAL_MESHES="${FABRICA_CGAL_MESHES}" FABRICA_CGAL_IMAGES="${FABRICA_CGAL_IMAGES}"
  FABRICA_CGAL_POINTS="${FABRICA_CGAL_POINTS}"
  FABRICA_SLICER_SURFACE="${CMAKE_CURRENT_SOURCE_DIR}/extract/slicer_surface.py"
  FABRICA_NIBABEL_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/extract/nibabel_fixtures.py")
fabrica_module(fabrica_extract_tests)
gtest_discover_tests(fabrica_extract_tests DISCOVERY_TIMEOUT 60)

find_package(PNG REQUIRED)
add_executable(fabrica_cli_tests
  cli/nifti_writer.cpp
  cli/extract_cli_test.cpp
  cli/full_disk_cli_test.cpp
  cli/interrupt_cli_test.cpp
  cli/view_cli_test.cpp
  exporters/images.cpp
)
target_link_libraries(fabrica_cli_tests PRIVATE fabrica::illustrate PNG::PNG GTest::gtest_main)
# The drag test's mouse: drives `fabrica view` with xdotool under xvfb-run.
add_executable(fabrica_window_driver cli/window_driver.cpp)
fabrica_module(fabrica_window_driver)
target_compile_definitions(fabrica_cli_tests PRIVATE FABRICA_BIN="$<TARGET_FILE:fabrica>" FABRICA_AAL="${FABRICA_AAL}"
  FABRICA_CGAL_MESHES="${FABRICA_CGAL_MESHES}" FABRICA_CGAL_IMAGES="${FABRICA_CGAL_IMAGES}"
  FABRICA_SCENES="${PROJECT_SOURCE_DIR}/scenes"
  FABRICA_WINDOW_DRIVER="$<TARGET_FILE:fabrica_window_driver>"
  FABRICA_NIBABEL_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/extract/nibabel_fixtures.py")
add_dependencies(fabrica_cli_tests fabrica fabrica_window_driver)
fabrica_module(fabrica_cli_tests)
gtest_discover_tests(fabrica_cli_tests DISCOVERY_TIMEOUT 60)

# The bad-input catalogue (bad/cases.toml and its inputs) and the bad volumes written by the test.
find_package(tomlplusplus REQUIRED)
add_executable(fabrica_bad_tests bad/catalogue_test.cpp bad/bad_volume_test.cpp cli/nifti_writer.cpp)
target_link_libraries(fabrica_bad_tests PRIVATE tomlplusplus::tomlplusplus GTest::gtest_main)
target_compile_definitions(fabrica_bad_tests PRIVATE FABRICA_BIN="$<TARGET_FILE:fabrica>"
  FABRICA_AAL="${FABRICA_AAL}" FABRICA_SCENES="${PROJECT_SOURCE_DIR}/scenes"
  FABRICA_BAD="${CMAKE_CURRENT_SOURCE_DIR}/bad")
add_dependencies(fabrica_bad_tests fabrica)
fabrica_module(fabrica_bad_tests)
gtest_discover_tests(fabrica_bad_tests DISCOVERY_TIMEOUT 60)

# A real client reads what Fabrica writes: VTK's PLY reader (Debian's python3-vtk9).
add_test(NAME PlyReadByVtk
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/ply_read_by_vtk.py $<TARGET_FILE:fabrica> ${FABRICA_AAL})

add_executable(fabrica_glrender_tests glrender/offscreen_test.cpp glrender/phantom_render_test.cpp
  glrender/smooth_phantom_render_test.cpp glrender/frame_render_test.cpp
  glrender/transparency_test.cpp glrender/polygon_render_test.cpp
  glrender/exr_test.cpp extract/phantoms.cpp)
find_package(OpenEXR CONFIG REQUIRED)
target_link_libraries(fabrica_glrender_tests PRIVATE fabrica::glrender fabrica::extract OpenEXR::OpenEXR
  GTest::gtest_main)
target_compile_definitions(fabrica_glrender_tests PRIVATE FABRICA_AAL="${FABRICA_AAL}")
fabrica_module(fabrica_glrender_tests)
# Mesa's EGL and llvmpipe keep allocations for the life of the process, made from JIT-compiled
# code that no LeakSanitizer suppression can name: leak checking is off for this binary only
# (every other sanitizer check stays on).
gtest_discover_tests(fabrica_glrender_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")

# The exporters against the real renderers they drive (Debian's povray and blender), and against
# glrender.
add_executable(fabrica_exporters_tests exporters/pov_test.cpp exporters/blender_test.cpp
  exporters/vector_test.cpp
  exporters/compare.cpp exporters/images.cpp extract/phantoms.cpp
  cli/nifti_writer.cpp)
target_link_libraries(fabrica_exporters_tests PRIVATE fabrica::exporters fabrica::glrender fabrica::extract
  nlohmann_json::nlohmann_json PNG::PNG GTest::gtest_main)
target_compile_definitions(fabrica_exporters_tests PRIVATE FABRICA_BIN="$<TARGET_FILE:fabrica>"
  FABRICA_SCENES="${PROJECT_SOURCE_DIR}/scenes" FABRICA_BLENDER_ADDON="${CMAKE_BINARY_DIR}/blender"
  FABRICA_BLENDER_ZIP="${CMAKE_BINARY_DIR}/fabrica_blender.zip")
add_dependencies(fabrica_exporters_tests fabrica fabrica_blender_addon)
fabrica_module(fabrica_exporters_tests)
gtest_discover_tests(fabrica_exporters_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
