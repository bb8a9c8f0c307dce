#include "args.h"

#include <cmath>

#include "fabrica/illustrate/errors.h"

namespace fabrica::cli {

void Args::value(const std::string& name, const std::string& alias) {
  takes_value_[name] = true;
  if (!alias.empty()) alias_[alias] = name;
}

void Args::flag(const std::string& name, const std::string& alias) {
  takes_value_[name] = false;
  if (!alias.empty()) alias_[alias] = name;
}

std::string Args::canonical(const std::string& arg) const {
  auto a = alias_.find(arg);
  return a == alias_.end() ? arg : a->second;
}

void Args::parse(int argc, char** argv, int first) {
  for (int n = first; n < argc; ++n) {
    std::string arg = argv[n];
    if (arg.size() < 2 || arg[0] != '-' || arg == "--") {
      positional_.push_back(arg);
      continue;
    }
    std::optional<std::string> inline_value;
    if (auto eq = arg.find('='); arg.rfind("--", 0) == 0 && eq != std::string::npos) {
      inline_value = arg.substr(eq + 1);
      arg = arg.substr(0, eq);
    }
    const std::string name = canonical(arg);
    auto it = takes_value_.find(name);
    if (it == takes_value_.end())
      throw Error(FileLoc("command line"), "unknown option '" + arg + "'");
    if (!it->second) {
      if (inline_value) throw Error(FileLoc("command line"), "option '" + arg + "' takes no value");
      values_[name].push_back("");
    } else if (inline_value) {
      values_[name].push_back(*inline_value);
    } else {
      if (n + 1 >= argc) throw Error(FileLoc("command line"), "option '" + arg + "' needs a value");
      values_[name].push_back(argv[++n]);
    }
  }
}

bool Args::has(const std::string& name) const { return values_.count(name) > 0; }

std::optional<std::string> Args::get(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end() || it->second.empty()) return std::nullopt;
  return it->second.back();
}

const std::vector<std::string>& Args::all(const std::string& name) const {
  static const std::vector<std::string> none;
  auto it = values_.find(name);
  return it == values_.end() ? none : it->second;
}

double Args::number(const std::string& name, double fallback) const {
  auto v = get(name);
  if (!v) return fallback;
  try {
    std::size_t used = 0;
    double x = std::stod(*v, &used);
    if (used == v->size() && std::isfinite(x)) return x;
  } catch (const std::exception&) {
  }
  throw Error(FileLoc("command line"), name + " expects a number, got '" + *v + "'");
}

long Args::integer(const std::string& name, long fallback) const {
  auto v = get(name);
  if (!v) return fallback;
  try {
    std::size_t used = 0;
    long x = std::stol(*v, &used);
    if (used == v->size()) return x;
  } catch (const std::exception&) {
  }
  throw Error(FileLoc("command line"), name + " expects an integer, got '" + *v + "'");
}

}  // namespace fabrica::cli
