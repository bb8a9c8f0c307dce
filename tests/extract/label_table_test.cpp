#include <gtest/gtest.h>

#include <fstream>

#include "fabrica/extract/label_table.h"
#include "fabrica/illustrate/errors.h"

namespace fabrica::test {
namespace {
namespace fs = std::filesystem;

fs::path write(const std::string& name, const std::string& text) {
  fs::path p =
      fs::temp_directory_path() / ("fabrica_lt_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(p) << text;
  return p;
}

TEST(LabelTable, ReadsMricronAtlasTables) {
  auto t = read_label_table(
      write("aal.nii.txt",
            "1 Precentral_L 2001\r\n2 Precentral_R 2002\r\n37 Hippocampus_L 4101\r\n\r\n"));
  EXPECT_EQ(t.names.size(), 3u);
  EXPECT_EQ(t.find("Hippocampus_L"), 37);
  EXPECT_EQ(t.find("hippocampus_l"), 37);
  EXPECT_EQ(t.find("Hippocampus"), std::nullopt);
  EXPECT_EQ(t.name_of(2), "Precentral_R");
  EXPECT_TRUE(t.colours.empty());  // the third field is a code, not a colour
}

using Rgb = std::array<std::uint8_t, 3>;

// Colours as each table gives them (0-255): ITK-SNAP's r g b before the quoted name, Slicer's
// and FreeSurfer's r g b a after the name, Slicer 5.6's Color_R, Color_G, Color_B columns.
TEST(LabelTable, ReadsEachTablesColours) {
  auto snap = read_label_table(write("snapc.label",
                                     "    0     0    0    0        0  0  0    \"Clear Label\"\n"
                                     "    5   255   10    3        1  1  1    \"Left kidney\"\n"));
  ASSERT_NE(snap.colour_of(5), nullptr);
  EXPECT_EQ(*snap.colour_of(5), (Rgb{255, 10, 3}));
  auto slicer = read_label_table(
      write("slicerc.ctbl", "# Color table file\n0 Background 0 0 0 0\n1 liver 221 130 101 255\n"));
  ASSERT_NE(slicer.colour_of(1), nullptr);
  EXPECT_EQ(*slicer.colour_of(1), (Rgb{221, 130, 101}));
  auto csv = read_label_table(write("colours.csv",
                                    "LabelValue,Name,Color_R,Color_G,Color_B,Color_A\r\n"
                                    "1,liver,221,130,101,255\r\n7,spleen,157,108,162,255\r\n"));
  ASSERT_NE(csv.colour_of(7), nullptr);
  EXPECT_EQ(*csv.colour_of(7), (Rgb{157, 108, 162}));
  EXPECT_EQ(csv.colour_of(2), nullptr);
  // A colour out of 0-255 or not a number: the file and line.
  for (const auto& [name, text] : std::vector<std::pair<std::string, std::string>>{
           {"big.ctbl", "1 liver 221 300 101 255\n"},
           {"word.csv", "LabelValue,Name,Color_R,Color_G,Color_B\n1,liver,221,x,101\n"}}) {
    try {
      read_label_table(write(name, text));
      ADD_FAILURE() << name;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("is not a colour value from 0 to 255"),
                std::string::npos)
          << e.what();
      EXPECT_GT(e.loc().line, 0) << name;
    }
  }
}

// MRIcron's atlases keep their colours in a binary LUT beside the volume (`aal.nii.lut`: 256
// reds, 256 greens, 256 blues): taken where the table beside has none; a file of another size
// is no such table.
TEST(LabelTable, MricronLutBesideGivesTheColours) {
  const fs::path dir = fs::temp_directory_path() / ("fabrica_lut_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "atlas.nii.gz") << "";
  std::ofstream(dir / "atlas.nii.txt") << "1 First 2001\n37 Second 4101\n";
  std::string lut(768, '\0');
  for (int k = 0; k < 3; ++k) lut[256 * k + 37] = static_cast<char>(10 + 100 * k);
  lut[1] = static_cast<char>(200);
  std::ofstream(dir / "atlas.nii.lut", std::ios::binary) << lut;
  auto t = label_table_beside(dir / "atlas.nii.gz");
  ASSERT_TRUE(t);
  ASSERT_NE(t->colour_of(37), nullptr);
  EXPECT_EQ(*t->colour_of(37), (Rgb{10, 110, 210}));
  EXPECT_EQ(*t->colour_of(1), (Rgb{200, 0, 0}));
  std::ofstream(dir / "atlas.nii.lut", std::ios::binary) << lut << "x";  // 769 bytes
  t = label_table_beside(dir / "atlas.nii.gz");
  ASSERT_TRUE(t);
  EXPECT_TRUE(t->colours.empty());
  fs::remove_all(dir);
}

TEST(LabelTable, ReadsItkSnapLabelFiles) {
  auto t = read_label_table(write("snap.label",
                                  "# ITK-SNAP Label Description File\n"
                                  "    0     0    0    0        0  0  0    \"Clear Label\"\n"
                                  "    5   255    0    0        1  1  1    \"Left kidney\"\n"));
  EXPECT_EQ(t.find("Left kidney"), 5);
  EXPECT_EQ(t.find("Clear Label"), 0);
}

TEST(LabelTable, ReadsSlicerColourTables) {
  auto t = read_label_table(
      write("slicer.ctbl",
            "# Color table file\n# 3 values\n0 Background 0 0 0 0\n1 liver 221 130 101 255\n"));
  EXPECT_EQ(t.find("liver"), 1);
}

// 3D Slicer 5.6's colour table, as its CSV writer writes it (slicer.readthedocs.io, "Color table
// CSV file format"): a header naming the columns, terminology columns beside, a name that holds a
// comma quoted, a colour without a name.
TEST(LabelTable, ReadsSlicer56CsvColourTables) {
  const fs::path csv =
      write("Segmentation-label_ColorTable.csv",
            "LabelValue,Name,Color_R,Color_G,Color_B,Color_A,Category_CodeValue\r\n"
            "1,liver,221,130,101,255,123037004\r\n"
            "2,\"kidney, left\",185,102,83,255,\r\n"
            "5,,10,20,30,255,\r\n"
            "7,spleen,157,108,162,255,\r\n");
  auto t = read_label_table(csv);
  EXPECT_EQ(t.find("liver"), 1);
  EXPECT_EQ(t.find("kidney, left"), 2);
  EXPECT_EQ(t.find("spleen"), 7);
  EXPECT_EQ(t.names.size(), 3u);
  EXPECT_EQ(t.name_of(5), "");
  // The columns in another order.
  EXPECT_EQ(
      read_label_table(write("order.csv", "Name,Color_R,LabelValue\nbone,1,4\n")).find("bone"), 4);
  // A bad number or no LabelValue column: file and line.
  try {
    read_label_table(write("badvalue.csv", "LabelValue,Name\n1,a\nx,b\n"));
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.loc().line, 3);
    EXPECT_NE(std::string(e.what()).find("LabelValue 'x' is not a number"), std::string::npos);
  }
  EXPECT_THROW(read_label_table(write("nocolumn.csv", "Value,Name,LabelValueX\n1,a,2\n")), Error);
  EXPECT_THROW(read_label_table(write("quote.csv", "LabelValue,Name\n1,\"open\n")), Error);
  // Found beside the label map Slicer exported it with.
  const fs::path volume = write("Segmentation-label.nrrd", "");
  EXPECT_EQ(find_label_table(volume), csv);
}

TEST(LabelTable, SuggestsNearNames) {
  auto t = read_label_table(
      write("near.txt", "37 Hippocampus_L 1\n38 Hippocampus_R 2\n1 Precentral_L 3\n"));
  auto near = t.near("Hipocampus_L");
  ASSERT_GE(near.size(), 2u);
  EXPECT_EQ(near[0], "Hippocampus_L");
  EXPECT_EQ(near[1], "Hippocampus_R");
}

TEST(LabelTable, ABadLineIsNamedByFileAndLine) {
  fs::path p = write("bad.txt", "1 a\nzz b\n");
  try {
    read_label_table(p);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.loc().line, 2);
    EXPECT_NE(std::string(e.what()).find(p.string() + ":2"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_label_table(write("dup.txt", "1 a\n1 b\n")), Error);
}

TEST(LabelTable, IsFoundBesideTheVolume) {
  fs::path dir = fs::temp_directory_path() / ("fabrica_lt_dir_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "atlas.nii.txt") << "1 x\n";
  EXPECT_EQ(find_label_table(dir / "atlas.nii.gz"), dir / "atlas.nii.txt");
  EXPECT_EQ(find_label_table(dir / "other.nii.gz"), std::nullopt);
  EXPECT_EQ(volume_stem("a/b/seg.seg.nrrd"), "seg");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace fabrica::test
