#include <gtest/gtest.h>

#include <fstream>

#include "fabrica/illustrate/errors.h"
#include "fabrica/illustrate/ply.h"

namespace fabrica {
namespace {
namespace fs = std::filesystem;

fs::path temp(const std::string& name) {
  return fs::temp_directory_path() / ("fabrica_ply_" + std::to_string(::getpid()) + "_" + name);
}

PointSet sample() {
  PointSet p;
  p.positions = {{1, 2, 3}, {-4.5f, 0.25f, 1e3f}, {0, 0, -7}};
  p.normals = {{1, 0, 0}, {0, 0.6f, 0.8f}, {0, -1, 0}};
  p.spacing = 0.75f;
  p.provenance = {"source /data/aal.nii.gz", "structure Hippocampus_L labels 37"};
  return p;
}

TEST(Ply, WriteThenReadGivesTheSamePointSet) {
  PointSet p = sample();
  fs::path f = temp("rt.ply");
  write_ply(p, f);
  PointSet q = read_ply(f);
  EXPECT_EQ(q.positions, p.positions);
  EXPECT_EQ(q.normals, p.normals);
  EXPECT_FLOAT_EQ(q.spacing, 0.75f);
  EXPECT_EQ(q.provenance, p.provenance);
  fs::remove(f);
}

TEST(Ply, TheHeaderIsStandardBinaryLittleEndian) {
  std::string bytes = ply_bytes(sample());
  EXPECT_EQ(bytes.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
  EXPECT_NE(bytes.find("element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                       "property float nx\nproperty float ny\nproperty float nz\nend_header\n"),
            std::string::npos);
  const std::size_t body = bytes.find("end_header\n") + 11;
  EXPECT_EQ(bytes.size() - body, 3u * 6u * 4u);
}

TEST(Ply, ProvenanceCannotBreakTheHeader) {
  PointSet p = sample();
  p.provenance = {"evil\nend_header\nelement vertex 99"};
  fs::path f = temp("evil.ply");
  write_ply(p, f);
  PointSet q = read_ply(f);
  EXPECT_EQ(q.size(), 3u);
  ASSERT_EQ(q.provenance.size(), 1u);
  EXPECT_EQ(q.provenance[0].find('\n'), std::string::npos);
  fs::remove(f);
}

// A comment is read as it would be written: "fabrica spacing" then a tab or a control character
// is the spacing (the fuzzer found it read as provenance, which came back as the spacing).
TEST(Ply, CommentsReadAsTheyWouldBeWritten) {
  const std::string body =
      "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
      "property float nx\nproperty float ny\nproperty float nz\nend_header\n0 0 0 0 0 1\n";
  fs::path f = temp("comments.ply");
  std::ofstream(f, std::ios::binary)
      << "ply\nformat ascii 1.0\ncomment fabrica spacing 1\ncomment fabrica spacing\t5\n"
         "comment \t fabrica \x01source\t a.nii \x7f\r\n"
      << body;
  PointSet q = read_ply(f);
  EXPECT_EQ(q.spacing, 5.0f);
  EXPECT_EQ(q.provenance, std::vector<std::string>{"source a.nii"});
  const std::string again = ply_bytes(q);
  std::ofstream(f, std::ios::binary) << again;
  PointSet r = read_ply(f);
  EXPECT_EQ(r.spacing, q.spacing);
  EXPECT_EQ(r.provenance, q.provenance);
  std::ofstream(f, std::ios::binary) << "ply\nformat ascii 1.0\ncomment fabrica spacing\x02 2.5\n"
                                     << body;
  EXPECT_EQ(read_ply(f).spacing, 2.5f);
  fs::remove(f);
}

TEST(Ply, ProvenanceThatWouldReadAsTheSpacingIsRefused) {
  PointSet p = sample();
  p.provenance = {"spacing\t9"};
  EXPECT_THROW(ply_bytes(p), Error);
  p.provenance = {"spacing"};  // no value: provenance, and it reads back as provenance
  fs::path f = temp("spacing-word.ply");
  write_ply(p, f);
  PointSet q = read_ply(f);
  EXPECT_EQ(q.spacing, 0.75f);
  EXPECT_EQ(q.provenance, p.provenance);
  fs::remove(f);
}

// PointSet::closed travels as one exact comment; provenance that would read as it is refused.
TEST(Ply, AClosedSurfaceReadsBackClosed) {
  PointSet p = sample();
  const fs::path f = temp("closed.ply");
  auto again = [&](const PointSet& x) {
    write_ply(x, f);
    return read_ply(f);
  };
  EXPECT_FALSE(again(p).closed);
  p.closed = true;
  EXPECT_NE(ply_bytes(p).find("comment fabrica closed surface\n"), std::string::npos);
  const PointSet q = again(p);
  EXPECT_TRUE(q.closed);
  EXPECT_EQ(q.provenance, p.provenance);
  p.provenance = {"closed\tsurface"};
  EXPECT_THROW(ply_bytes(p), Error);
  p.provenance = {"closed surface, mostly"};  // not the whole comment: provenance
  p.closed = false;
  const PointSet r = again(p);
  EXPECT_FALSE(r.closed);
  EXPECT_EQ(r.provenance, p.provenance);
  fs::remove(f);
}

TEST(Ply, ReadsAsciiWithExtraPropertiesAndFaces) {
  fs::path f = temp("ascii.ply");
  std::ofstream(f)
      << "ply\nformat ascii 1.0\nelement vertex 2\nproperty double x\nproperty double y\n"
         "property double z\nproperty uchar red\nelement face 1\nproperty list uchar int "
         "vertex_indices\n"
         "end_header\n1 2 3 255\n4 5 6 0\n3 0 1 1\n";
  PointSet q = read_ply(f);
  ASSERT_EQ(q.size(), 2u);
  EXPECT_EQ(q.positions[1], glm::vec3(4, 5, 6));
  EXPECT_TRUE(q.normals.empty());
  fs::remove(f);
}

TEST(Ply, TruncatedAndMalformedFilesAreErrors) {
  std::string bytes = ply_bytes(sample());
  fs::path f = temp("short.ply");
  std::ofstream(f, std::ios::binary) << bytes.substr(0, bytes.size() - 5);
  EXPECT_THROW(read_ply(f), Error);
  std::ofstream(f, std::ios::binary)
      << "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\n"
         "property float x\nproperty float y\nproperty float z\nend_header\n";
  EXPECT_THROW(read_ply(f), Error);
  std::ofstream(f, std::ios::binary) << "plx\n";
  EXPECT_THROW(read_ply(f), Error);
  EXPECT_THROW(read_ply(temp("missing.ply")), Error);
  fs::remove(f);
}

}  // namespace
}  // namespace fabrica
