#pragma once
// Running the real renderers (povray, blender) the exporters hand their scenes to: from an
// argument vector, never through a shell.

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace fabrica {

// The program's absolute path: `name` itself when it holds a '/', else the first executable
// `name` in a folder of $PATH; nullopt when there is none.
std::optional<std::filesystem::path> find_program(const std::string& name);

struct ProcessOutput {
  int exit_code = -1;  // 128 + the signal's number when a signal ended it
  std::string output;  // standard output and standard error together, as printed
};

// Runs argv[0] (a path, see find_program) with the arguments argv[1..] in folder `cwd`, stdin
// from /dev/null, no other open file of this process, and this process's environment with `env`
// ("NAME=value") added or replacing; waits for it. `on_output` gets each piece of its standard
// output and standard error as it arrives (for progress); everything is also collected in the
// result. Throws Error when the program cannot be started.
ProcessOutput run_process(const std::vector<std::string>& argv, const std::filesystem::path& cwd,
                          const std::function<void(std::string_view)>& on_output = {},
                          const std::vector<std::string>& env = {});

// The lines of a program's output as it arrives: give it each piece run_process() passes on;
// it calls `on_line` with each line once its '\n' or '\r' (progress lines) has come.
std::function<void(std::string_view)> each_line(std::function<void(const std::string&)> on_line);

}  // namespace fabrica
