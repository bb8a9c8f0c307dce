#include "fabrica/illustrate/strings.h"

#include <gtest/gtest.h>

namespace fabrica {
namespace {

TEST(Strings, EditDistance) {
  EXPECT_EQ(edit_distance("Hipocampus_L", "Hippocampus_L"), 1u);
  EXPECT_EQ(edit_distance("", "abc"), 3u);
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
}

TEST(Strings, PrintableUtf8KeepsGoodTextAndReplacesTheRest) {
  const std::string fffd = "\xEF\xBF\xBD";
  EXPECT_EQ(printable_utf8("Hippocampus_L"), "Hippocampus_L");
  // Two-, three- and four-byte characters pass unchanged.
  EXPECT_EQ(printable_utf8("Gehirn\xC3\xA4 \xD0\xBC\xE8\x84\x91 \xF0\x9F\xA7\xA0"),
            "Gehirn\xC3\xA4 \xD0\xBC\xE8\x84\x91 \xF0\x9F\xA7\xA0");
  // Control characters (C0, DEL and C1) become spaces.
  EXPECT_EQ(printable_utf8(std::string("a\nb\tc\x7f"
                                       "d\0e",
                                       9)),
            "a b c d e");
  EXPECT_EQ(printable_utf8("x\xC2\x85y"), "x y");
  // Latin-1, a lone continuation byte, a truncated sequence: one U+FFFD per bad byte.
  EXPECT_EQ(printable_utf8("K\xF6rper"), "K" + fffd + "rper");
  EXPECT_EQ(printable_utf8("\x80"), fffd);
  EXPECT_EQ(printable_utf8("\xE8\x84"), fffd + fffd);
  // Overlong forms, UTF-16 surrogates and code points past U+10FFFF are not UTF-8.
  EXPECT_EQ(printable_utf8("\xC0\xAF"), fffd + fffd);
  EXPECT_EQ(printable_utf8("\xE0\x80\xAF"), fffd + fffd + fffd);
  EXPECT_EQ(printable_utf8("\xED\xA0\x80"), fffd + fffd + fffd);
  EXPECT_EQ(printable_utf8("\xF4\x90\x80\x80"), fffd + fffd + fffd + fffd);
  // U+FFFE and U+FFFF are UTF-8 but not characters XML allows: one U+FFFD each.
  EXPECT_EQ(printable_utf8("a\xEF\xBF\xBE"
                           "b\xEF\xBF\xBF"),
            "a" + fffd + "b" + fffd);
}

}  // namespace
}  // namespace fabrica
