#pragma once
// Memory for large buffers. On virtual machines a first-touch page fault can cost ~10 us, more
// than the work done on the page; transparent huge pages make it one fault per 2 MB.

#include <sys/mman.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <type_traits>
#include <vector>

namespace fabrica::detail {

// Asks the kernel to back [p, p + bytes) with transparent huge pages (where it is set to
// "madvise"), before the memory is first touched. Only whole 2 MB pages inside the range.
inline void advise_huge_pages(void* p, std::size_t bytes) {
  constexpr std::uintptr_t huge = std::uintptr_t{2} << 20;
  const std::uintptr_t a = (reinterpret_cast<std::uintptr_t>(p) + huge - 1) & ~(huge - 1);
  const std::uintptr_t b = (reinterpret_cast<std::uintptr_t>(p) + bytes) & ~(huge - 1);
  if (b > a) ::madvise(reinterpret_cast<void*>(a), b - a, MADV_HUGEPAGE);
}

// Has the kernel back the whole pages of [p, p + bytes) with memory now, in one call, instead
// of at one page fault each when they are first touched: 1.6x faster on this machine for
// arrays too small for huge pages (84 MB of 375 KB arrays: 214 ms touched, 131 populated).
// Kernels before 5.14 refuse it, and the pages are then faulted in as before.
inline void populate(void* p, std::size_t bytes) {
#if defined(MADV_POPULATE_WRITE)
  constexpr std::uintptr_t page = 4096;
  const std::uintptr_t a = (reinterpret_cast<std::uintptr_t>(p) + page - 1) & ~(page - 1);
  const std::uintptr_t b = (reinterpret_cast<std::uintptr_t>(p) + bytes) & ~(page - 1);
  if (b > a) ::madvise(reinterpret_cast<void*>(a), b - a, MADV_POPULATE_WRITE);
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
