#pragma once
// A progress bar with rate and ETA on stderr, shown only when stderr is a terminal.
#include <chrono>
#include <cstdint>
#include <string>

namespace filmdem {

class ProgressBar {
 public:
  ProgressBar(std::string label, std::uint64_t total, bool quiet = false);
  ~ProgressBar();
  // Sets the amount of work done; `status` is extra text shown after the bar.
  void update(std::uint64_t done, const std::string& status = "");
  void finish();

 private:
  std::string label_;
  std::uint64_t total_;
  bool active_;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace filmdem
