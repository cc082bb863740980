#pragma once
// The engine's rows (particles) cut into one block per thread of about equal work, each block
// into chunks of up to 256 consecutive rows: a thread runs its own block's chunks and then takes
// what the others have left, one compare-and-swap per chunk. Which thread runs a chunk never
// changes a result: every pass writes per-row or per-entry values, summed afterwards in a fixed
// order.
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
    for (int b = 0; b < nb; ++b)
      left_[b].chunks.store(pack(block_[b], block_[b + 1]), std::memory_order_relaxed);
#pragma omp parallel num_threads(nb)
    {
      // Own block first, from its front; then whatever the others left, from their backs, so
      // that a block's owner and a thread helping it work at opposite ends (chunks taken by
      // turns from one end moved between the cores' caches, pass after pass). With fewer
      // threads than blocks granted, the same loop still takes every chunk once.
      const int t = omp_get_thread_num();
      for (int k = 0; k < nb; ++k) {
        const int b = (t + k) % nb;
        for (;;) {
          const std::size_t c = take(left_[b].chunks, k == 0);
          if (c == none) break;
          body(lo_[c], hi_[c], c, t);
        }
      }
    }
  }

 private:
  // The chunks of a block not yet taken, [front, back), as one word: taking from either end is
  // one compare-and-swap. 32 bits each suffice: rows are 32-bit indices in the engine's lists.
  struct alignas(64) Left {  // one cache line each: the threads take chunks at once
    std::atomic<std::uint64_t> chunks{0};
  };
  static constexpr std::size_t none = static_cast<std::size_t>(-1);
  static std::uint64_t pack(std::size_t front, std::size_t back) {
    return (static_cast<std::uint64_t>(front) << 32) | static_cast<std::uint64_t>(back);
  }
  // The next chunk from the front (or the back) of what is left, none when nothing is.
  static std::size_t take(std::atomic<std::uint64_t>& left, bool front) {
    std::uint64_t now = left.load(std::memory_order_relaxed);
    for (;;) {
      const std::size_t f = static_cast<std::size_t>(now >> 32),
                        b = static_cast<std::size_t>(now & 0xffffffffu);
      if (f >= b) return none;
      const std::uint64_t next = front ? pack(f + 1, b) : pack(f, b - 1);
      if (left.compare_exchange_weak(now, next, std::memory_order_relaxed))
        return front ? f : b - 1;
    }
  }
  // Chunk c is rows [lo_[c], hi_[c]), block b chunks [block_[b], block_[b + 1]).
  std::vector<std::size_t> lo_, hi_, block_;
  std::unique_ptr<Left[]> left_;
};

}  // namespace filmdem::dem
