#include "filmdem/dem/thread_blocks.hpp"

namespace filmdem::dem {

void ThreadBlocks::make(const std::vector<std::uint8_t>& mask, int nb,
                        const std::function<double(std::size_t)>& work) {
  const std::size_t n = mask.size();
  std::vector<std::size_t> block(static_cast<std::size_t>(nb) + 1, n);
  block[0] = 0;
  if (nb > 1) {
    auto masked_work = [&](std::size_t i) { return mask[i] ? work(i) : 0.0; };
    double total = 0;
    for (std::size_t i = 0; i < n; ++i) total += masked_work(i);
    double acc = 0;
    int b = 1;
    for (std::size_t i = 0; i < n && b < nb; ++i) {
      acc += masked_work(i);
      while (b < nb && acc >= total * b / nb) block[b++] = i + 1;
    }
  }
  // Chunks of 256 rows (the last of a block shorter): small enough to rebalance a stalled
  // thread's block, large enough that taking one (a compare-and-swap) costs nothing.
  constexpr std::size_t chunk = 256;
  lo_.clear();
  hi_.clear();
  block_.assign(1, 0);
  for (int b = 0; b < nb; ++b) {
    std::size_t lo = block[b];
    while (lo < block[b + 1]) {
      if (!mask[lo]) {
        ++lo;
        continue;
      }
      std::size_t hi = lo + 1;
      while (hi < block[b + 1] && hi < lo + chunk && mask[hi]) ++hi;
      lo_.push_back(lo);
      hi_.push_back(hi);
      lo = hi;
    }
    block_.push_back(lo_.size());
  }
  left_.reset(new Left[static_cast<std::size_t>(nb)]);
}

}  // namespace filmdem::dem
