# extract/: inputs to geometry in world millimetres. The only module that sees ITK and
# OpenMesh; their headers stay in src/volume_io.cpp and src/mesh_io.cpp.
find_package(ZLIB REQUIRED)
find_package(LibXml2 REQUIRED)  # the label tables in NIfTI header extensions (src/label_table.cpp)
find_package(OpenMesh REQUIRED)
# CGAL (Debian's libcgal-dev, header-only) in src/point_cloud.cpp and src/inr.cpp (its ImageIO,
# with zlib); src/resample.cpp's sampler and grid are Fabrica's own (BENCHMARKS.md).
find_package(CGAL REQUIRED)
find_package(Eigen3 3.1 REQUIRED)  # CGAL's jet fitting (src/point_cloud.cpp)
include(CGAL_Eigen3_support)
# DCMTK's dcmseg (Debian's libdcmtk-dev): DICOM SEG, in src/dicom_seg.cpp alone.
find_package(DCMTK REQUIRED CONFIG)
# ITKNIFTI: ITK's niftilib itself, for its datatype sizes in src/nifti_check.cpp.
find_package(ITK 5.2 REQUIRED COMPONENTS ITKCommon ITKIOImageBase ITKIONIFTI ITKNIFTI ITKIONRRD
  ITKIOMeta ITKIOGDCM ITKMesh)

add_library(fabrica_extract
  src/dicom_seg.cpp
  src/grid.cpp
  src/inr.cpp
  src/isosurface.cpp
  src/label_table.cpp
  src/mask_folder.cpp
  src/mesh_io.cpp
  src/mgh.cpp
  src/nifti_check.cpp
  src/point_cloud.cpp
  src/resample.cpp
  src/scene_objects.cpp
  src/selection.cpp
  src/smooth_surface.cpp
  src/subsample.cpp
  src/surface.cpp
  src/volume_io.cpp
)
add_library(fabrica::extract ALIAS fabrica_extract)
target_include_directories(fabrica_extract PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fabrica_extract PUBLIC fabrica::illustrate PRIVATE ${ITK_LIBRARIES} DCMTK::dcmseg DCMTK::dcmfg DCMTK::dcmiod DCMTK::dcmdata DCMTK::oflog DCMTK::ofstd OpenMeshCore OpenMeshTools CGAL::CGAL CGAL::Eigen3_support ZLIB::ZLIB LibXml2::LibXml2 Threads::Threads)
target_include_directories(fabrica_extract SYSTEM PRIVATE ${ITK_INCLUDE_DIRS})
fabrica_module(fabrica_extract)
if(FABRICA_FUZZ)
  target_compile_options(fabrica_extract PRIVATE -include ${PROJECT_SOURCE_DIR}/tests/fuzz/itk_for_clang.h)
endif()
