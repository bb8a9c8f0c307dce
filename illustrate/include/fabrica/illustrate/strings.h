#pragma once
// Small string helpers shared by the modules: error messages, and names as text for other
// programs.

#include <cstddef>
#include <string>

namespace fabrica {

// Levenshtein distance: single-character insertions, deletions and substitutions.
std::size_t edit_distance(const std::string& a, const std::string& b);

// `text` as printable UTF-8, for formats that take names as text (XML, PDF metadata): every byte
// that does not start a well-formed UTF-8 sequence (overlong forms, surrogates and code points
// past U+10FFFF included) becomes U+FFFD, and so does each non-character U+FFFE and U+FFFF that
// XML forbids; every control character (C0, DEL, C1) becomes a space.
std::string printable_utf8(const std::string& text);

}  // namespace fabrica
