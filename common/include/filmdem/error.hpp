#pragma once
// Error classes every tool maps to its exit status (0 success, 1 data/runtime error, 2 usage
// error).
#include <stdexcept>
#include <string>

namespace filmdem {

// A problem with input data or at run time: exit status 1.
struct DataError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A problem with the command line or a parameter value: exit status 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A run stopped by a signal after saving what it could: exit status 128 + signal.
struct Interrupted : std::runtime_error {
  Interrupted(const std::string& what, int sig) : std::runtime_error(what), signal(sig) {}
  int signal;
};

}  // namespace filmdem
