// fabrica: segmented scans and anatomical meshes to textbook-style illustrations.
#include <sys/auxv.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <new>
#include <string>

#include "commands.h"
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/interrupt.h"

namespace {

constexpr const char* kUsage = R"(usage: fabrica <command> [options]

commands:
  info FILE                     what a volume or point set holds
  extract INPUT -o OUT.ply      surface points and normals of segmented structures
  render SCENE.toml -o OUT.png  an illustration, drawn offscreen with OpenGL
  view SCENE.toml               the illustration in a window, every parameter live
  export pov SCENE.toml -o DIR  the same view as a POV-Ray scene (--render OUT.png: render it)
  export blender SCENE -o DIR   the same view as a bundle for Blender's add-on (--render OUT.png)
  export svg|pdf SCENE -o OUT   the same view as a vector illustration (SVG layers or PDF)

Run 'fabrica <command> --help' for a command's options.
)";

}  // namespace

namespace {

// llvmpipe zero-fills each new framebuffer (a print render's are 100-300 MB), a page fault a
// 4 KiB page. glibc asks for transparent huge pages for malloc's large blocks only when told so
// at start-up, so `render` starts itself again once with that tunable added; a user's own
// GLIBC_TUNABLES setting of it is kept. If the exec fails, it runs on as it is; so it does
// where /proc/self/exe is not the program the kernel started (under Valgrind it is Valgrind's
// tool, which refuses to be run directly).
void ask_for_huge_pages(char** argv) {
#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
  const char* started = reinterpret_cast<const char*>(getauxval(AT_EXECFN));
  struct stat self = {};
  struct stat program = {};
  if (!started || ::stat("/proc/self/exe", &self) != 0 || ::stat(started, &program) != 0 ||
      self.st_dev != program.st_dev || self.st_ino != program.st_ino)
    return;
  constexpr const char* kTunable = "glibc.malloc.hugetlb";
  const char* found = std::getenv("GLIBC_TUNABLES");
  if (found && std::strstr(found, kTunable)) return;
  const bool had = found != nullptr;
  const std::string before = had ? found : "";
  const std::string value = (before.empty() ? "" : before + ":") + kTunable + "=1";
  if (setenv("GLIBC_TUNABLES", value.c_str(), 1) != 0) return;
  execv("/proc/self/exe", argv);
  if (had)
    setenv("GLIBC_TUNABLES", before.c_str(), 1);
  else
    unsetenv("GLIBC_TUNABLES");
#else
  (void)argv;
#endif
}

int run(int argc, char** argv) {
  const std::string command = argv[1];
  try {
    if (command == "info") return fabrica::cli::info_command(argc, argv);
    if (command == "extract") return fabrica::cli::extract_command(argc, argv);
    if (command == "render") return fabrica::cli::render_command(argc, argv);
    if (command == "export") return fabrica::cli::export_command(argc, argv);
    if (command == "view") return fabrica::cli::view_command(argc, argv);
    if (command == "--help" || command == "-h" || command == "help") {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (command == "--version") {
      std::puts("fabrica 0.1.0");
      return 0;
    }
    std::fprintf(stderr, "fabrica: unknown command '%s'\n%s", command.c_str(), kUsage);
    return 2;
  } catch (const fabrica::Error& e) {
    fabrica::wait_if_interrupted();  // the interruption's own line, not this one
    std::fprintf(stderr, "fabrica: %s\n", e.what());
    return 1;
  } catch (const std::bad_alloc&) {
    fabrica::wait_if_interrupted();
    std::fprintf(stderr, "fabrica: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    fabrica::wait_if_interrupted();
    std::fprintf(stderr, "fabrica: %s\n", fabrica::one_line(e.what()).c_str());
    return 1;
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  if (std::strcmp(argv[1], "render") == 0) ask_for_huge_pages(argv);
  fabrica::handle_interruptions();  // before any other thread starts
  const int code = run(argc, argv);
  fabrica::wait_if_interrupted();
  return code;
}
