#pragma once
// Counter-based random numbers (Philox4x32-10; Salmon et al., SC'11 "Parallel random numbers: as
// easy as 1, 2, 3"). A stream is keyed by (seed, stream, object index): the numbers an object gets
// do not depend on which thread draws them or in which order objects are processed.
#include <array>
#include <cmath>
#include <cstdint>

namespace filmdem {

class CounterRng {
 public:
  CounterRng(std::uint64_t seed, std::uint32_t stream, std::uint64_t object)
      : key_{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32)},
        ctr_{0u, stream, static_cast<std::uint32_t>(object),
             static_cast<std::uint32_t>(object >> 32)} {}

  std::uint32_t next_u32() {
    if (used_ == 4) refill();
    return block_[used_++];
  }
  // Uniform in (0, 1): never exactly 0 or 1, safe for log().
  double uniform() {
    const std::uint64_t hi = next_u32(), lo = next_u32();
    const std::uint64_t bits = ((hi << 32) | lo) >> 11;  // 53 random bits
    return (static_cast<double>(bits) + 0.5) * (1.0 / 9007199254740992.0);
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  double normal() {  // Box-Muller; one value per call keeps the stream position simple.
    const double u1 = uniform(), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }
  // Integer in [0, n) (n > 0), by rejection so that it is unbiased.
  std::uint64_t below(std::uint64_t n) {
    const std::uint64_t limit = UINT64_MAX - UINT64_MAX % n;
    for (;;) {
      const std::uint64_t r = (static_cast<std::uint64_t>(next_u32()) << 32) | next_u32();
      if (r < limit) return r % n;
    }
  }
  // Number of 32-bit words drawn so far; what a checkpoint needs to resume the stream.
  std::uint64_t position() const { return ctr_[0] * 4ull - (4 - used_); }
  void seek(std::uint64_t words) {
    ctr_[0] = static_cast<std::uint32_t>(words / 4);
    used_ = 4;
    const unsigned skip = static_cast<unsigned>(words % 4);
    if (skip) {
      refill();
      used_ = skip;
    }
  }

 private:
  void refill() {
    std::array<std::uint32_t, 4> c = ctr_;
    std::array<std::uint32_t, 2> k = key_;
    for (int round = 0; round < 10; ++round) {
      const std::uint64_t p0 = 0xD2511F53ull * c[0], p1 = 0xCD9E8D57ull * c[2];
      c = {static_cast<std::uint32_t>(p1 >> 32) ^ c[1] ^ k[0], static_cast<std::uint32_t>(p1),
           static_cast<std::uint32_t>(p0 >> 32) ^ c[3] ^ k[1], static_cast<std::uint32_t>(p0)};
      k[0] += 0x9E3779B9u;
      k[1] += 0xBB67AE85u;
    }
    block_ = c;
    ++ctr_[0];
    used_ = 0;
  }
  std::array<std::uint32_t, 2> key_;
  std::array<std::uint32_t, 4> ctr_;
  std::array<std::uint32_t, 4> block_{};
  unsigned used_ = 4;
};

}  // namespace filmdem
