# Benchmarks: Fabrica side by side with the peers named in the issues. Results and the
# commands that reproduce them are in BENCHMARKS.md.
find_package(ITK 5.2 REQUIRED COMPONENTS ITKCommon ITKIOImageBase ITKIONIFTI ITKBinaryMathematicalMorphology
  ITKMathematicalMorphology ITKImageIntensity ITKImageFeature ITKThresholding)
add_executable(bench_extract extract_bench.cpp itk_chain.cpp)
target_include_directories(bench_extract SYSTEM PRIVATE ${ITK_INCLUDE_DIRS})
target_link_libraries(bench_extract PRIVATE fabrica::extract ${ITK_LIBRARIES})
fabrica_module(bench_extract)

add_executable(bench_render render_bench.cpp)
target_link_libraries(bench_render PRIVATE fabrica::glrender)
fabrica_module(bench_render)

add_executable(bench_compose compose_bench.cpp)
target_link_libraries(bench_compose PRIVATE fabrica::glrender fabrica::extract)
fabrica_module(bench_compose)

find_package(CGAL REQUIRED)
add_executable(bench_resample resample_bench.cpp)
target_link_libraries(bench_resample PRIVATE fabrica::extract CGAL::CGAL)
fabrica_module(bench_resample)

add_executable(bench_isosurface isosurface_bench.cpp)
target_link_libraries(bench_isosurface PRIVATE fabrica::extract)
fabrica_module(bench_isosurface)

add_executable(bench_polygons polygon_bench.cpp)
target_link_libraries(bench_polygons PRIVATE fabrica::glrender fabrica::extract)
fabrica_module(bench_polygons)

# Issue 3's experiment: the occluders' depth by llvmpipe's rasteriser or by a compute shader.
# (epoxy and EGL as glrender/CMakeLists.txt finds them)
add_executable(bench_compute_splat compute_splat.cpp)
target_link_libraries(bench_compute_splat PRIVATE PkgConfig::EPOXY PkgConfig::EGL)
fabrica_module(bench_compute_splat)

add_executable(bench_smooth smooth_bench.cpp)
target_link_libraries(bench_smooth PRIVATE fabrica::extract)
fabrica_module(bench_smooth)
