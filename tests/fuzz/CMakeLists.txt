# Fuzz targets over every reader, the scene language and the exporters' user strings.
#
# FABRICA_FUZZ=ON (clang only: scripts/fuzz.sh configures build-fuzz/): each target is a
# libFuzzer program, fuzz_NAME, and the libraries are instrumented with ASan and UBSan.
# Otherwise each target is built with replay_main.cpp as fuzz_NAME_replay, and ctest runs it over
# its committed seed corpus (corpus/NAME/) and the inputs that once broke it (regressions/NAME/).
set(fuzz_dir ${CMAKE_CURRENT_SOURCE_DIR})

function(fabrica_fuzzer name)
  cmake_parse_arguments(F "" "" "LIBS;INPUTS" ${ARGN})
  if(FABRICA_FUZZ)
    set(target fuzz_${name})
    add_executable(${target} ${name}_fuzzer.cpp)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
    add_dependencies(fabrica_fuzzers ${target})
  else()
    set(target fuzz_${name}_replay)
    add_executable(${target} ${name}_fuzzer.cpp replay_main.cpp)
    set(inputs ${fuzz_dir}/corpus/${name})
    if(EXISTS ${fuzz_dir}/regressions/${name})
      list(APPEND inputs ${fuzz_dir}/regressions/${name})
    endif()
    add_test(NAME Fuzz.${name}.Replay COMMAND ${target} ${inputs} ${F_INPUTS})
    # Leaks inside ITK's MetaIO and cairo on some inputs (lsan.supp says which); Fabrica's own
    # code stays under LeakSanitizer.
    set_tests_properties(Fuzz.${name}.Replay PROPERTIES
      ENVIRONMENT "LSAN_OPTIONS=suppressions=${fuzz_dir}/lsan.supp:print_suppressions=0")
  endif()
  target_link_libraries(${target} PRIVATE ${F_LIBS})
  fabrica_module(${target})
endfunction()

if(FABRICA_FUZZ)
  add_custom_target(fabrica_fuzzers)
endif()
fabrica_fuzzer(scene LIBS fabrica::illustrate INPUTS ${PROJECT_SOURCE_DIR}/scenes)
fabrica_fuzzer(ply LIBS fabrica::illustrate)
fabrica_fuzzer(label_table LIBS fabrica::extract)
fabrica_fuzzer(volume LIBS fabrica::extract)
fabrica_fuzzer(inr LIBS fabrica::extract)
fabrica_fuzzer(mgh LIBS fabrica::extract)
fabrica_fuzzer(dicom_seg LIBS fabrica::extract)
fabrica_fuzzer(mesh LIBS fabrica::extract)
fabrica_fuzzer(point_cloud LIBS fabrica::extract)
find_package(LibXml2 REQUIRED)
fabrica_fuzzer(export LIBS fabrica::exporters nlohmann_json::nlohmann_json LibXml2::LibXml2)
