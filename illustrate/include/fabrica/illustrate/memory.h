#pragma once
// Memory for large buffers. On virtual machines a first-touch page fault can cost ~10 us, more
// than the work done on the page; transparent huge pages make it one fault per 2 MB.

#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <type_traits>
#include <vector>

namespace fabrica::detail {

// madvise(advice) over the whole pages of `page` bytes (a power of two) inside [p, p + bytes).
inline void advise_whole_pages(void* p, std::size_t bytes, std::uintptr_t page, int advice) {
  const std::uintptr_t a = (reinterpret_cast<std::uintptr_t>(p) + page - 1) & ~(page - 1);
  const std::uintptr_t b = (reinterpret_cast<std::uintptr_t>(p) + bytes) & ~(page - 1);
  if (b > a) ::madvise(reinterpret_cast<void*>(a), b - a, advice);
}

// Asks the kernel to back [p, p + bytes) with transparent huge pages (where it is set to
// "madvise"), before the memory is first touched. Only whole 2 MB pages inside the range.
inline void advise_huge_pages(void* p, std::size_t bytes) {
  advise_whole_pages(p, bytes, std::uintptr_t{2} << 20, MADV_HUGEPAGE);
}

// Has the kernel back the whole pages inside [p, p + bytes) with memory now, in one call,
// instead of at one page fault each when they are first touched (BENCHMARKS.md: the 512^3
// extraction). Nothing else changes: the contents stay as they were. Where the kernel (before
// Linux 5.14) or the system does not offer it, nothing is done and the pages are faulted in as
// before.
inline void populate(void* p, std::size_t bytes) {
#if defined(__linux__)
#if defined(MADV_POPULATE_WRITE)
  constexpr int advice = MADV_POPULATE_WRITE;
#else
  constexpr int advice = 23;  // Linux's value, for C libraries older than the kernel
#endif
  static const std::uintptr_t page = [] {
    const long size = ::sysconf(_SC_PAGESIZE);
    return static_cast<std::uintptr_t>(size > 0 ? size : 4096);
  }();
  advise_whole_pages(p, bytes, page, advice);
#else
  (void)p;
  (void)bytes;
#endif
}

// A vector of n value-initialised elements whose storage was advised, and populated, before
// it was touched.
template <class T>
std::vector<T> huge_vector(std::size_t n) {
  std::vector<T> v;
  v.reserve(n);
  advise_huge_pages(v.data(), n * sizeof(T));
  populate(v.data(), n * sizeof(T));
  v.resize(n);
  return v;
}

// n elements of a trivial type, left untouched (no zeroing pass: each page is first touched
// where it is first written, by whichever thread writes it), advised as huge_vector()'s.
template <class T>
std::unique_ptr<T[]> huge_array(std::size_t n) {
  static_assert(std::is_trivially_default_constructible_v<T>);
  std::unique_ptr<T[]> p(new T[n]);
  advise_huge_pages(p.get(), n * sizeof(T));
  return p;
}

}  // namespace fabrica::detail
