#include "fabrica/illustrate/limits.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace fabrica {

std::uint64_t physical_memory() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  std::uint64_t memory =
      pages > 0 && page > 0 ? std::uint64_t(pages) * std::uint64_t(page) : std::uint64_t{8} << 30;
  // In a container, the cgroup's limit is what the process may use ("max": none).
  if (std::FILE* f = std::fopen("/sys/fs/cgroup/memory.max", "r")) {
    unsigned long long limit = 0;
    if (std::fscanf(f, "%llu", &limit) == 1 && limit > 0)
      memory = std::min<std::uint64_t>(memory, limit);
    std::fclose(f);
  }
  return memory;
}

std::uint64_t memory_budget() { return physical_memory() / 2; }

std::string format_bytes(double bytes) {
  static const char* kUnits[] = {"bytes", "kB", "MB", "GB", "TB", "PB", "EB"};
  if (!std::isfinite(bytes) || bytes < 0) return "an unbounded amount";
  int u = 0;
  // Three significant figures after rounding: 999.6 is "1.00 kB", not "1000 bytes".
  auto rounded = [&](double b) {
    const double scale = b < 10 ? 100 : b < 100 ? 10 : 1;
    return std::round(b * scale) / scale;
  };
  while (rounded(bytes) >= 1000 && u < 6) bytes /= 1000, ++u;
  char buf[32];
  const double r = rounded(bytes);
  if (u == 0)
    std::snprintf(buf, sizeof buf, "%.0f bytes", bytes);
  else
    std::snprintf(buf, sizeof buf,
                  r < 10    ? "%.2f %s"
                  : r < 100 ? "%.1f %s"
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
