#pragma once
// The engine's rows (particles) cut into one block per thread of about equal work, each block
// into chunks of up to 256 consecutive rows: a thread runs its own block's chunks and then takes
// what the others have left, one atomic add per chunk. Which thread runs a chunk never changes a
// result: every pass writes per-row or per-entry values, summed afterwards in a fixed order.
#include <omp.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

namespace filmdem::dem {

class ThreadBlocks {
 public:
  // Blocks over the rows with mask[i] set (runs of them: in a distributed run the owned or the
  // held primaries), cut where the running sum of work(i) passes each 1/blocks of the total.
  void make(const std::vector<std::uint8_t>& mask, int blocks,
            const std::function<double(std::size_t)>& work);
  bool empty() const { return block_.empty(); }
  int blocks() const { return static_cast<int>(block_.size()) - 1; }
  std::size_t chunks() const { return lo_.size(); }
  // Rows [lo(c), hi(c)) of chunk c.
  std::size_t lo(std::size_t c) const { return lo_[c]; }
  std::size_t hi(std::size_t c) const { return hi_[c]; }

  // body(lo, hi, chunk, thread) once for every chunk.
  template <class Body>
  void for_each(Body&& body) const {
    const int nb = blocks();
    if (nb <= 1) {
      for (std::size_t c = 0; c < lo_.size(); ++c) body(lo_[c], hi_[c], c, 0);
      return;
    }
    for (int b = 0; b < nb; ++b) next_[b].next.store(block_[b], std::memory_order_relaxed);
#pragma omp parallel num_threads(nb)
    {
      // Own block first, then whatever the others left; with fewer threads than blocks granted,
      // the same loop still takes every chunk once.
      const int t = omp_get_thread_num();
      for (int k = 0; k < nb; ++k) {
        const int b = (t + k) % nb;
        for (;;) {
          const std::size_t c = next_[b].next.fetch_add(1, std::memory_order_relaxed);
          if (c >= block_[b + 1]) break;
          body(lo_[c], hi_[c], c, t);
        }
      }
    }
  }

 private:
  struct alignas(64) Counter {  // one cache line each: the threads take chunks at once
    std::atomic<std::size_t> next{0};
  };
  // Chunk c is rows [lo_[c], hi_[c]), block b chunks [block_[b], block_[b + 1]).
  std::vector<std::size_t> lo_, hi_, block_;
  std::unique_ptr<Counter[]> next_;
};

}  // namespace filmdem::dem
