#pragma once
// Work spread over the cores, for the few loops worth it (extraction, classification).

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace fabrica::detail {

// Worker threads for `items` pieces of work: the request (0 = one per core), never more than
// the cores or the pieces.
inline int worker_count(int requested, std::size_t items) {
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int want = requested > 0 ? std::min(requested, cores) : cores;
  return static_cast<int>(std::max<std::size_t>(1, std::min<std::size_t>(want, items)));
}

// Runs fn(w) for w in [0, workers), w = 0 on the calling thread. Every thread is joined
// whatever happens; then the exception of the lowest-numbered worker that threw is rethrown.
template <class Fn>
void parallel(int workers, Fn&& fn) {
  std::vector<std::exception_ptr> errors(workers);
  auto guarded = [&](int w) {
    try {
      fn(w);
    } catch (...) {
      errors[w] = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  try {
    for (int w = 1; w < workers; ++w) pool.emplace_back(guarded, w);
  } catch (...) {
    // Could not start another thread: callers pull their work from shared counters (as
    // parallel_pieces() does), so the threads already running, and this one, still do all of it.
  }
  guarded(0);
  for (auto& t : pool) t.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

// Runs fn(k, w) for every piece k in [0, pieces), on `workers` threads (0 = one per core),
// each taking the next piece; w is the worker running it, in [0, worker_count()).
template <class Fn>
void parallel_pieces(std::size_t pieces, int workers, Fn&& fn) {
  std::atomic<std::size_t> next{0};
  parallel(worker_count(workers, pieces), [&](int w) {
    for (std::size_t k; (k = next.fetch_add(1)) < pieces;) fn(k, w);
  });
}

}  // namespace fabrica::detail
