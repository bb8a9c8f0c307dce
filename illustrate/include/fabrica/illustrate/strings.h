#pragma once
// Small string helpers shared by the modules' error messages.

#include <cstddef>
#include <string>

namespace fabrica {

// Levenshtein distance: single-character insertions, deletions and substitutions.
std::size_t edit_distance(const std::string& a, const std::string& b);

}  // namespace fabrica
