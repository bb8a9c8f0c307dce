// The bad-input catalogue (cases.toml beside this file): each case a `fabrica` command on one
// broken input, run twice: with no output in place, and with an output already there. Each run
// must exit with the case's code and one line on stderr naming the file, the place and the
// problem; leave no output and no temporary; and leave the existing output as it was.
#include <gtest/gtest.h>

#include <toml++/toml.h>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "../cli/nifti_writer.h"

namespace fabrica::test {
namespace {
namespace fs = std::filesystem;

struct Case {
  std::string name;
  std::vector<std::string> run, says;
  std::map<std::string, std::string> write;
  std::string keeps;  // for an output folder: the file placed in it for the second run
  int exit = 1;
};

// Test names and failure messages show the case's name, not its bytes.
void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

std::vector<Case> load_cases() {
  const fs::path file = fs::path(FABRICA_BAD) / "cases.toml";
  toml::table t;
  try {
    t = toml::parse_file(file.string());
  } catch (const toml::parse_error& e) {
    ADD_FAILURE() << file << ": " << e;
    return {};
  }
  std::vector<Case> out;
  auto strings = [](const toml::node* n) {
    std::vector<std::string> v;
    if (const toml::array* a = n ? n->as_array() : nullptr)
      for (const auto& e : *a) v.push_back(e.value_or(std::string()));
    return v;
  };
  if (const toml::array* cases = t["case"].as_array())
    for (const auto& c : *cases) {
      const toml::table& ct = *c.as_table();
      Case k;
      k.name = ct["name"].value_or(std::string());
      k.run = strings(ct.get("run"));
      k.says = strings(ct.get("says"));
      k.keeps = ct["keeps"].value_or(std::string());
      k.exit = ct["exit"].value_or(1);
      if (const toml::table* w = ct["write"].as_table())
        for (const auto& [name, text] : *w)
          k.write[std::string(name.str())] = text.value_or(std::string());
      out.push_back(std::move(k));
    }
  return out;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Every file under `dir`, with its contents.
std::map<std::string, std::string> tree(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    out[fs::relative(e.path(), dir).string()] = e.is_regular_file() ? slurp(e.path()) : "/";
  return out;
}

class BadCatalogue : public ::testing::TestWithParam<Case> {};

TEST_P(BadCatalogue, OneLineNoOutputOldOutputKept) {
  const Case& c = GetParam();
  ASSERT_FALSE(c.run.empty()) << c.name << ": no run";
  ASSERT_FALSE(c.says.empty()) << c.name << ": no says";
  const fs::path dir = fs::temp_directory_path() /
                       ("fabrica_catalogue_" + std::to_string(::getpid()) + "_" + c.name);
  const fs::path out = dir / "outputs";
  fs::remove_all(dir);
  fs::create_directories(out);
  const std::map<std::string, std::string> values = {{"{in}", std::string(FABRICA_BAD) + "/inputs"},
                                                     {"{dir}", dir.string()},
                                                     {"{out}", out.string()},
                                                     {"{aal}", FABRICA_AAL},
                                                     {"{scenes}", FABRICA_SCENES}};
  auto expand = [&](std::string s) {
    for (const auto& [key, value] : values)
      for (std::size_t at; (at = s.find(key)) != std::string::npos;)
        s.replace(at, key.size(), value);
    return s;
  };
  for (const auto& [name, text] : c.write) std::ofstream(dir / name) << expand(text);

  std::vector<std::string> argv = {FABRICA_BIN};
  fs::path output;  // what -o names
  for (std::size_t i = 0; i < c.run.size(); ++i) {
    argv.push_back(expand(c.run[i]));
    if (i > 0 && (c.run[i - 1] == "-o" || c.run[i - 1] == "--output")) output = argv.back();
  }
  for (const bool existing : {false, true}) {
    SCOPED_TRACE(existing ? "with an output in place" : "with no output");
    // The second run finds a file where the output goes (inside it, for an output folder),
    // when that place is in the case's own folder.
    fs::path precious;
    if (existing && !output.empty() && output.string().rfind(out.string(), 0) == 0 &&
        output.parent_path() == out) {
      precious = c.keeps.empty() ? output : output / c.keeps;
      fs::create_directories(precious.parent_path());
      std::ofstream(precious) << "precious";
    }
    const auto before = tree(out);
    const ProcessResult r = run(argv, kGlChildEnv);
    EXPECT_EQ(r.code, c.exit) << r.err;
    EXPECT_LT(r.code, 128) << "crashed: " << r.err;
    ASSERT_FALSE(r.err.empty());
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "not one line: " << r.err;
    for (const auto& s : c.says) {
      const std::string want = expand(s);
      EXPECT_NE(r.err.find(want), std::string::npos) << "'" << want << "' not in: " << r.err;
    }
    // Nothing written, nothing left half-written, nothing overwritten.
    EXPECT_EQ(tree(out), before);
    if (!precious.empty()) {
      EXPECT_EQ(slurp(precious), "precious");
    }
    fs::remove_all(out);
    fs::create_directories(out);
  }
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Cases, BadCatalogue, ::testing::ValuesIn(load_cases()),
                         [](const ::testing::TestParamInfo<Case>& i) { return i.param.name; });

}  // namespace
}  // namespace fabrica::test
