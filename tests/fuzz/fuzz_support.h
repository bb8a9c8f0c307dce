#pragma once
// What the fuzz targets share: the input as a file (Fabrica's readers take paths, as its users
// give them), and a check that stops the run with a message when an invariant breaks.
//
// Each target defines LLVMFuzzerTestOneInput. Built with FABRICA_FUZZ (clang), libFuzzer drives
// it; in the ordinary build replay_main.cpp runs it over the committed corpus and the inputs
// that once crashed, as a ctest.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

namespace fabrica::fuzz {

// Stops the run: libFuzzer keeps the input that got here as a crash.
[[noreturn]] inline void fail(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz invariant broken: %s: %s\n", what, detail.c_str());
  std::abort();
}
#define FABRICA_FUZZ_CHECK(cond, detail) ((cond) ? (void)0 : ::fabrica::fuzz::fail(#cond, (detail)))

// With FABRICA_FUZZ_VERBOSE set, says what became of an input (to check that seeds reach past
// the first error).
inline void note(const std::string& what) {
  static const bool verbose = std::getenv("FABRICA_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "  %s\n", what.c_str());
}

// A folder of this process's own for inputs and outputs, removed at exit. Its name is as long
// whatever the process id (ten digits): paths end up in messages, and a path one character
// longer takes other branches, which would make a seeded fuzzing run differ from one machine
// to the next.
inline std::filesystem::path process_dir() {
  char name[32];
  std::snprintf(name, sizeof name, "fabrica-fuzz-%010ld", static_cast<long>(::getpid()));
  return std::filesystem::temp_directory_path() / name;
}
inline const std::filesystem::path& work_dir() {
  static const std::filesystem::path dir = [] {
    std::filesystem::path d = process_dir();
    std::filesystem::create_directories(d);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(process_dir(), ec);
    });
    return d;
  }();
  return dir;
}

// Writes the bytes to work_dir()/name and returns the path.
inline std::filesystem::path input_file(const std::string& name, std::string_view bytes) {
  std::filesystem::path p = work_dir() / name;
  std::ofstream(p, std::ios::binary | std::ios::trunc).write(bytes.data(), bytes.size());
  return p;
}

// What every reader's Error must be: one line, naming the file it was given.
inline void expect_error(const std::exception& e, const std::filesystem::path& file) {
  const std::string what = e.what();
  note(what);
  FABRICA_FUZZ_CHECK(what.find('\n') == std::string::npos, what);
  FABRICA_FUZZ_CHECK(what.find(file.string()) != std::string::npos, what);
}

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

}  // namespace fabrica::fuzz
