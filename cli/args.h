#pragma once
// A small command-line parser: options are declared, then parsed; an unknown option, a
// missing value or a stray argument is an Error naming it.

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace fabrica::cli {

class Args {
 public:
  // `name` like "--output"; `alias` like "-o". A value option takes the next argument (or
  // "--name=value"); repeated value options keep every value.
  void value(const std::string& name, const std::string& alias = "");
  void flag(const std::string& name, const std::string& alias = "");
  // Parses argv[first..argc). Throws Error.
  void parse(int argc, char** argv, int first);

  bool has(const std::string& name) const;
  std::optional<std::string> get(const std::string& name) const;  // the last value
  const std::vector<std::string>& all(const std::string& name) const;
  const std::vector<std::string>& positional() const { return positional_; }
  double number(const std::string& name, double fallback) const;  // throws on a non-number
  long integer(const std::string& name, long fallback) const;

 private:
  std::string canonical(const std::string& arg) const;
  std::map<std::string, bool> takes_value_;
  std::map<std::string, std::string> alias_;
  std::map<std::string, std::vector<std::string>> values_;
  std::vector<std::string> positional_;
};

}  // namespace fabrica::cli
