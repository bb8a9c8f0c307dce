#include "fabrica/illustrate/limits.h"

#include <gtest/gtest.h>

#include <cmath>

namespace fabrica {
namespace {

TEST(Limits, FormatsBytesInDecimalUnits) {
  EXPECT_EQ(format_bytes(0), "0 bytes");
  EXPECT_EQ(format_bytes(999), "999 bytes");
  EXPECT_EQ(format_bytes(1000), "1.00 kB");
  EXPECT_EQ(format_bytes(17179869184.0), "17.2 GB");
  EXPECT_EQ(format_bytes(123456789012.0), "123 GB");
  EXPECT_EQ(format_bytes(2.8e13), "28.0 TB");
  // Rounding never gives four figures.
  EXPECT_EQ(format_bytes(999.6), "1.00 kB");
  EXPECT_EQ(format_bytes(9996), "10.0 kB");
  EXPECT_EQ(format_bytes(99970), "100 kB");
  EXPECT_EQ(format_bytes(std::nan("")), "an unbounded amount");
}

TEST(Limits, TheBudgetIsHalfThePhysicalMemory) {
  EXPECT_GT(physical_memory(), std::uint64_t{1} << 30);
  EXPECT_EQ(memory_budget(), physical_memory() / 2);
}

TEST(Limits, WorkOverTheBudgetIsRefusedWithWhatItNeeds) {
  const double budget = double(memory_budget());
  EXPECT_NO_THROW(check_memory(FileLoc("scene.toml"), "an image", budget));
  EXPECT_NO_THROW(check_memory(FileLoc("scene.toml"), "an image", 0));
  try {
    check_memory(FileLoc("scene.toml", 3), "a 65536 x 65536 image", 4 * budget);
    FAIL() << "not refused";
  } catch (const Error& e) {
    const std::string what = e.what();
    const std::string want = "scene.toml:3: a 65536 x 65536 image needs " +
                             format_bytes(4 * budget) + " of memory, more than the " +
                             format_bytes(budget);
    EXPECT_EQ(what.rfind(want, 0), 0u) << what;
    EXPECT_NE(what.find(format_bytes(double(physical_memory()))), std::string::npos) << what;
  }
  // A size that is not a number is never within the budget.
  EXPECT_THROW(check_memory(FileLoc("x"), "y", std::nan("")), Error);
  EXPECT_THROW(check_memory(FileLoc("x"), "y", INFINITY), Error);
}

}  // namespace
}  // namespace fabrica
