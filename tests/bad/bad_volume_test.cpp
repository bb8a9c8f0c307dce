// Bad volumes the test writes itself (the rest of the catalogue is cases.toml): each case gives
// one line naming the file and the problem, a non-zero exit, no output file, and leaves an
// existing output file as it was.
#include <gtest/gtest.h>

#include <fstream>
#include <limits>
#include <sstream>

#include "../cli/nifti_writer.h"

namespace fabrica::test {
namespace {
namespace fs = std::filesystem;

class BadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("fabrica_bad_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs `fabrica extract ARGS -o OUT` twice: once with no OUT and once with a good OUT in
  // place. Both must fail with one line that mentions `names`, leave no output and keep the old.
  void expect_rejected(std::vector<std::string> args, const std::vector<std::string>& names,
                       const std::string& out_name = "out.ply") {
    fs::path out = dir_ / "outputs" / out_name;
    fs::create_directories(out.parent_path());
    for (bool existing : {false, true}) {
      if (existing) std::ofstream(out) << "precious";
      std::vector<std::string> argv = {FABRICA_BIN, "extract"};
      argv.insert(argv.end(), args.begin(), args.end());
      argv.insert(argv.end(), {"-o", out.string()});
      ProcessResult r = run(argv);
      EXPECT_NE(r.code, 0) << r.err;
      EXPECT_LT(r.code, 128) << "crashed: " << r.err;
      ASSERT_FALSE(r.err.empty());
      EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "not one line: " << r.err;
      for (const auto& n : names)
        EXPECT_NE(r.err.find(n), std::string::npos) << "'" << n << "' not in: " << r.err;
      if (existing) {
        std::ifstream in(out);
        std::stringstream s;
        s << in.rdbuf();
        EXPECT_EQ(s.str(), "precious");
        fs::remove(out);
      }
      // Nothing written: no output, no temporary left behind.
      EXPECT_TRUE(fs::is_empty(out.parent_path()))
          << fs::directory_iterator(out.parent_path())->path();
    }
  }

  fs::path dir_;
};

TEST_F(BadInput, MissingFile) {
  expect_rejected({(dir_ / "nope.nii.gz").string(), "--label", "1"},
                  {"nope.nii.gz", "no such file"});
}

TEST_F(BadInput, TruncatedNiftiGz) {
  std::ifstream in(FABRICA_AAL, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  fs::path half = dir_ / "truncated.nii.gz", nearly = dir_ / "nearly.nii.gz";
  std::ofstream(half, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  // A few bytes short: ITK 5.2 reads this one without complaint.
  std::ofstream(nearly, std::ios::binary) << bytes.substr(0, bytes.size() - 12);
  expect_rejected({half.string(), "--label", "37"}, {"truncated.nii.gz", "truncated"});
  expect_rejected({nearly.string(), "--label", "37"}, {"nearly.nii.gz", "truncated"});
}

TEST_F(BadInput, TruncatedNifti) {
  fs::path f = dir_ / "short.nii";
  write_nifti(f, {{16, 16, 16}, 2, std::string(16 * 16 * 10, '\1')});
  expect_rejected({f.string(), "--label", "1"}, {"short.nii"});
}

TEST_F(BadInput, HeaderClaimingATrillionVoxels) {
  fs::path f = dir_ / "huge.nii";
  write_nifti(f, {{10000, 10000, 10000}, 2, std::string(64, '\1')});
  expect_rejected({f.string(), "--label", "1"}, {"huge.nii", "1000000000000 voxels"});
}

TEST_F(BadInput, SelectionMatchingNothing) {
  expect_rejected({FABRICA_AAL, "--label", "200"}, {"aal.nii.gz", "matches nothing"});
  fs::path f = dir_ / "dark.nii";
  write_nifti(f, {{8, 8, 8}, 16, std::string(8 * 8 * 8 * 4, '\0')});
  expect_rejected({f.string(), "--threshold", "100"}, {"dark.nii", "matches nothing"});
}

TEST_F(BadInput, UnknownLabelNameListsNearNames) {
  expect_rejected({FABRICA_AAL, "--label", "Hipocampus_L"},
                  {"aal.nii.gz", "Hipocampus_L", "Hippocampus_L", "Hippocampus_R"});
}

TEST_F(BadInput, NanIntensities) {
  std::vector<float> v(8 * 8 * 8, 500.0f);
  v[3 + 8 * (4 + 8 * 5)] = std::numeric_limits<float>::quiet_NaN();
  fs::path f = dir_ / "nan.nii";
  write_nifti(f,
              {{8, 8, 8}, 16, std::string(reinterpret_cast<const char*>(v.data()), v.size() * 4)});
  expect_rejected({f.string(), "--threshold", "100"}, {"nan.nii", "NaN", "(3, 4, 5)"});
}

TEST_F(BadInput, TwoDimensionalImage) {
  fs::path f = dir_ / "flat.nii";
  write_nifti(f, {{16, 16}, 2, std::string(256, '\1')});
  expect_rejected({f.string(), "--label", "1"}, {"flat.nii", "2D image"});
}

// A detached MetaImage whose data file is a device is refused, not read for ever.
TEST_F(BadInput, MetaImageDataThatIsADevice) {
  fs::path f = dir_ / "zero.mhd";
  std::ofstream(f) << "ObjectType = Image\nNDims = 3\nDimSize = 8 8 8\nElementType = MET_UCHAR\n"
                      "ElementDataFile = /dev/zero\n";
  expect_rejected({f.string(), "--label", "1"},
                  {"zero.mhd:5:", "its data file /dev/zero is not a regular file"});
}

// One voxel, or a line of voxels, is not called 2D.
TEST_F(BadInput, OneVoxelOrALineOfThem) {
  fs::path f = dir_ / "voxel.nii";
  write_nifti(f, {{1, 1, 1}, 2, std::string(1, '\1')});
  expect_rejected({f.string(), "--label", "1"},
                  {"voxel.nii", "image of 1 x 1 x 1 voxels, one voxel thick along two axes"});
  fs::path g = dir_ / "line.nii";
  write_nifti(g, {{5, 1, 1}, 2, std::string(5, '\1')});
  expect_rejected({g.string(), "--label", "1"}, {"line.nii", "image of 5 x 1 x 1 voxels"});
}

TEST_F(BadInput, FourDimensionalImage) {
  fs::path f = dir_ / "time.nii";
  write_nifti(f, {{4, 4, 4, 3}, 2, std::string(192, '\1')});
  expect_rejected({f.string(), "--label", "1"}, {"time.nii", "4D image"});
}

TEST_F(BadInput, OutputFolderThatCannotBeWritten) {
  auto expect_one_line = [](const ProcessResult& r, const std::string& name) {
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_NE(r.err.find(name), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
  };
  expect_one_line(run({FABRICA_BIN, "extract", FABRICA_AAL, "--label", "37", "-o",
                       "/nonexistent-fabrica/out.ply"}),
                  "/nonexistent-fabrica");
  fs::path file = dir_ / "plain";
  std::ofstream(file) << "x";
  expect_one_line(run({FABRICA_BIN, "extract", FABRICA_AAL, "--label", "37", "-o",
                       (file / "out.ply").string()}),
                  "not a folder");
  expect_one_line(
      run({FABRICA_BIN, "extract", FABRICA_AAL, "--all-labels", "-o", (file / "sub").string()}),
      "not a folder");
  expect_one_line(run({FABRICA_BIN, "extract", FABRICA_AAL, "--all-labels", "-o", file.string()}),
                  "not a folder");
  // Nothing but the plain file is left in the folder.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

TEST_F(BadInput, NotAnImage) {
  fs::path f = dir_ / "notes.nii";
  std::ofstream(f) << "these are not voxels";
  expect_rejected({f.string(), "--label", "1"}, {"notes.nii"});
}

TEST_F(BadInput, UnknownOption) {
  ProcessResult r =
      run({FABRICA_BIN, "extract", FABRICA_AAL, "--lable", "37", "-o", (dir_ / "o.ply").string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("--lable"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "o.ply"));
}

// `fabrica export`: each mistake is one line naming what is wrong, and no folder is written.
TEST_F(BadInput, ExportMistakes) {
  const std::string scene = std::string(FABRICA_SCENES) + "/brain.toml";
  const fs::path out = dir_ / "pov", file = dir_ / "a_file";
  std::ofstream(file) << "precious";
  struct Case {
    std::vector<std::string> args;
    std::string says;
    std::vector<std::string> env;
  };
  const std::vector<Case> cases = {
      {{"export", "povx", scene, "-o", out.string()}, "unknown export format \"povx\"", {}},
      {{"export", "pov", scene}, "missing -o DIR", {}},
      {{"export", "pov", scene, "-o", file.string()}, "a_file: exists and is not a folder", {}},
      {{"export", "pov", scene, "-o", out.string(), "--render", "x.jpg"},
       "x.jpg: --render writes a .png",
       {}},
      {{"export", "pov", scene, "-o", out.string(), "--render", (dir_ / "x.png").string()},
       "POV-Ray is not installed",
       {"PATH=" + dir_.string()}},
      {{"export", "pov", (dir_ / "none.toml").string(), "-o", out.string()}, "none.toml", {}},
      {{"export", "pov", scene, "-o", out.string(), "--width", "0"}, "--width", {}},
      {{"export", "blender", scene, "-o", out.string(), "--render", (dir_ / "x.png").string()},
       "Blender is not installed",
       {"PATH=" + dir_.string()}},
      {{"export", "blender", scene, "-o", out.string(), "--samples", "0"},
       "--samples must be in [1, 65536]",
       {}},
      {{"export", "blender", scene, "-o", out.string(), "--blend", "x.blend"},
       "--blend saves the scene that --render imports",
       {}},
      {{"export", "blender", scene, "-o", out.string(), "--render", (dir_ / "x.png").string(),
        "--blend", "x.txt"},
       "x.txt: --blend writes a .blend file",
       {}},
      {{"export", "svg", scene, "-o", out.string()},
       "pov: fabrica export svg writes a .svg file",
       {}},
      {{"export", "pdf", scene}, "missing -o OUT.pdf", {}},
      {{"export", "svg", scene, "-o", (dir_ / "x.svg").string(), "--render", "x.png"},
       "fabrica export svg takes no --render",
       {}},
      {{"export", "pov", scene, "-o", out.string(), "--merge-silhouettes"},
       "--merge-silhouettes is an option of fabrica export svg and pdf",
       {}},
      {{"export", "pov", scene, "-o", out.string(), "--samples", "4"},
       "--samples and --blend are options of fabrica export blender",
       {}},
      {{"export", "blender", scene, "-o", out.string(), "--render", (dir_ / "x.png").string()},
       "FABRICA_BLENDER_ADDON names no folder",
       {"FABRICA_BLENDER_ADDON=" + dir_.string()}},
  };
  for (const Case& c : cases) {
    std::vector<std::string> argv = {FABRICA_BIN};
    argv.insert(argv.end(), c.args.begin(), c.args.end());
    ProcessResult r = run(argv, c.env);
    EXPECT_EQ(r.code, 1) << c.says << ": " << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "not one line: " << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << "'" << c.says << "' not in: " << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.says;
  }
  std::ifstream in(file);
  std::string kept;
  std::getline(in, kept);
  EXPECT_EQ(kept, "precious");
}

}  // namespace
}  // namespace fabrica::test
