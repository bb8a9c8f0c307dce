// The scene language: any text either parses to a scene or throws one Error naming the place,
// and a scene that parses saves to TOML that parses back to the same scene.
#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/scene.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fabrica;
  const std::string text(fuzz::as_text(data, size));
  // Beside the scene, a file for relative sources to name (only its existence is checked).
  static const std::filesystem::path path = [] {
    fuzz::input_file("points.ply", "");
    return fuzz::work_dir() / "scene.toml";
  }();
  Scene scene;
  try {
    scene = parse_scene(text, path);
  } catch (const Error& e) {
    const std::string what = e.what();
    fuzz::note(what);
    FABRICA_FUZZ_CHECK(what.find('\n') == std::string::npos, what);
    FABRICA_FUZZ_CHECK(what.rfind(path.string(), 0) == 0, what);
    return 0;
  }
  fuzz::note(std::to_string(scene.objects.size()) + " objects");
  const std::string saved = save_scene(scene);
  Scene again;
  try {
    again = parse_scene(saved, path);
  } catch (const Error& e) {
    fuzz::fail("a saved scene parses", std::string(e.what()) + "\n" + saved);
  }
  FABRICA_FUZZ_CHECK(again == scene, saved);
  return 0;
}
