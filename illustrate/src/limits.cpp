#include "fabrica/illustrate/limits.h"

#include <unistd.h>

#include <cstdio>

namespace fabrica {

std::uint64_t physical_memory() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? std::uint64_t(pages) * std::uint64_t(page)
                               : std::uint64_t{8} << 30;
}

std::uint64_t memory_budget() { return physical_memory() / 2; }

std::string format_bytes(double bytes) {
  static const char* kUnits[] = {"bytes", "kB", "MB", "GB", "TB", "PB", "EB"};
  int u = 0;
  while (bytes >= 1000 && u < 6) bytes /= 1000, ++u;
  char buf[32];
  if (u == 0)
    std::snprintf(buf, sizeof buf, "%.0f bytes", bytes);
  else
    std::snprintf(buf, sizeof buf,
                  bytes < 10    ? "%.2f %s"
                  : bytes < 100 ? "%.1f %s"
                                : "%.0f %s",
                  bytes, kUnits[u]);
  return buf;
}

void check_memory(const FileLoc& loc, const std::string& what, double bytes) {
  if (bytes <= double(memory_budget())) return;  // NaN is refused too
  throw Error(loc, what + " needs " + format_bytes(bytes) + " of memory, more than the " +
                       format_bytes(double(memory_budget())) + " (half of this machine's " +
                       format_bytes(double(physical_memory())) + ") Fabrica gives one task");
}

}  // namespace fabrica
