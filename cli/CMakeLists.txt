# cli/: the one program, `fabrica`, which wires the modules together.
add_executable(fabrica
  main.cpp
  args.cpp
  progress.cpp
  info_command.cpp
  extract_command.cpp
  render_command.cpp
  export_command.cpp
  view_command.cpp
  view.cpp
)
target_link_libraries(fabrica PRIVATE fabrica::extract fabrica::glrender fabrica::exporters fabrica::illustrate)
fabrica_module(fabrica)
# The program lands at build/fabrica.
set_target_properties(fabrica PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
