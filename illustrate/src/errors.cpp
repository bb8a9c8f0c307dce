#include "fabrica/illustrate/errors.h"

#include <cctype>
#include <sstream>

namespace fabrica {

std::string FileLoc::str() const {
  std::ostringstream s;
  s << (file.empty() ? "<input>" : file);
  if (line > 0) {
    s << ':' << line;
    if (column > 0) s << ':' << column;
  }
  return s.str();
}

std::ostream& operator<<(std::ostream& os, const FileLoc& loc) { return os << loc.str(); }

Error::Error(FileLoc loc, const std::string& reason)
    : std::runtime_error(loc.str() + ": " + one_line(reason)),
      loc_(std::move(loc)),
      reason_(reason) {}

std::string one_line(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  bool space = false;
  for (char c : text) {
    if (std::isspace(static_cast<unsigned char>(c))) {
      space = !out.empty();
    } else {
      if (space) out += ' ';
      space = false;
      out += c;
    }
  }
  return out;
}

}  // namespace fabrica
