#pragma once
// A minimal NIfTI-1 (.nii) writer for crafting inputs that no library would write: headers
// that lie about their size, 2D and 4D images, NaN voxels.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace fabrica::test {

struct NiftiSpec {
  std::vector<std::int64_t> dims;  // 1 to 7 sizes
  short datatype = 2;              // 2 uint8, 4 int16, 16 float32
  std::string data;                // raw voxel bytes (may be shorter than the header claims)
};

void write_nifti(const std::filesystem::path& path, const NiftiSpec& spec);

// A runnable process: exit code and what it printed.
struct ProcessResult {
  int code = -1;
  std::string out, err;
  long minor_faults = 0;  // the child's page faults served without I/O (getrusage's ru_minflt)
  long peak_kb = 0;       // the child's peak resident memory (ru_maxrss)
};
// Runs the program with these arguments (argv, no shell), stdin closed, in this process's
// environment with `extra_env` ("NAME=value" entries) added or replacing its own.
ProcessResult run(const std::vector<std::string>& args,
                  const std::vector<std::string>& extra_env = {});

// For commands that make an OpenGL context: Mesa's EGL and llvmpipe keep allocations for the
// life of the process (LeakSanitizer reports 112 bytes in allocations made from JIT-compiled
// code, which no suppression can name). Leak checking is off in those child processes only.
inline const std::vector<std::string> kGlChildEnv = {"ASAN_OPTIONS=detect_leaks=0"};

}  // namespace fabrica::test
