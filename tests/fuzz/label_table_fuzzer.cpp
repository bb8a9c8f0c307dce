// Label tables (MRIcron, ITK-SNAP, 3D Slicer's text and CSV): any bytes either read to a table
// whose every name is found again by find(), or throw one Error naming the file.
#include "fabrica/extract/label_table.h"
#include "fabrica/illustrate/errors.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fabrica;
  const auto path = fuzz::input_file("labels.txt", fuzz::as_text(data, size));
  LabelTable table;
  try {
    table = read_label_table(path);
  } catch (const Error& e) {
    fuzz::expect_error(e, path);
    return 0;
  }
  fuzz::note(std::to_string(table.names.size()) + " names");
  for (const auto& [label, name] : table.names) {
    FABRICA_FUZZ_CHECK(table.name_of(label) == name, name);
    const auto found = table.find(name);
    FABRICA_FUZZ_CHECK(found.has_value(), name);
    FABRICA_FUZZ_CHECK(table.name_of(*found) == name, name);
    table.near(name);
  }
  return 0;
}
