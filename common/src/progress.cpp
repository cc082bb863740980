#include "filmdem/progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace filmdem {

ProgressBar::ProgressBar(std::string label, std::uint64_t total, bool quiet)
    : label_(std::move(label)),
      total_(total),
      active_(!quiet && isatty(STDERR_FILENO)),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

ProgressBar::~ProgressBar() {
  finish();
}

void ProgressBar::update(std::uint64_t done, const std::string& status) {
  if (!active_) return;
  const auto now = std::chrono::steady_clock::now();
  // Quiet for the first two seconds (short jobs show nothing), then at most 5 redraws a second.
  if (now - start_ < std::chrono::seconds(2) || now - last_ < std::chrono::milliseconds(200))
    return;
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double frac = total_ ? static_cast<double>(done) / static_cast<double>(total_) : 0.0;
  const double rate = elapsed > 0 ? static_cast<double>(done) / elapsed : 0.0;
  const double eta = rate > 0 ? static_cast<double>(total_ - std::min(done, total_)) / rate : 0.0;
  const int width = 30, filled = static_cast<int>(frac * width);
  std::fprintf(stderr, "\r%s [%-*.*s] %5.1f%% %.3g/s ETA %.0fs %s\033[K", label_.c_str(), width,
               filled, "##############################", 100 * frac, rate, eta, status.c_str());
  std::fflush(stderr);
}

void ProgressBar::finish() {
  if (active_ && last_ != start_) std::fprintf(stderr, "\n");
  active_ = false;
}

}  // namespace filmdem
