#pragma once
// The options every filmdem tool shares, and the main() wrapper that maps errors to exit codes.
#include <boost/program_options.hpp>
#include <cstdint>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "filmdem/provenance.hpp"

namespace filmdem {

namespace po = boost::program_options;

struct CommonOptions {
  std::vector<std::string> inputs;  // positional file names; "-" is stdin
  std::string output;               // -o; "-" is stdout
  std::uint64_t seed = 1;
  int threads = 0;  // 0: OpenMP default
  bool quiet = false;
  std::string command_line;
  std::string start_time;
};

class Cli {
 public:
  // `usage` is the synopsis after the tool name; `example` a full command line shown first in
  // --help.
  Cli(std::string tool, std::string usage, std::string summary, std::string example);
  po::options_description& options() { return tool_options_; }
  // Positional arguments: at most `max` (use -1 for any number), at least `min`.
  void inputs(int min, int max) {
    min_inputs_ = min;
    max_inputs_ = max;
  }
  void needs_output(bool v) { needs_output_ = v; }
  // Parses argv; prints --help / --version and exits 0 for them; throws UsageError otherwise.
  po::variables_map parse(int argc, const char* const* argv);
  const CommonOptions& common() const { return common_; }
  const std::string& tool() const { return tool_; }
  // The provenance entry for this run (settings filled from the parsed options).
  ProvenanceEntry provenance(const po::variables_map& vm, bool uses_seed) const;
  // Value limits checked at parse time (usage error naming the option). Without one: every
  // floating-point option must be finite and every integer option >= 0, except those declared
  // signed.
  void at_least(const std::string& option, double low);
  void positive(const std::string& option);
  void within(const std::string& option, double low, double high, bool low_open = false,
              bool high_open = false);
  void allow_negative(const std::string& option) { signed_.insert(option); }
  // An output path: its folder exists and is writable, it is not a folder, not an input file.
  void check_output(const std::string& path, const std::string& option) const;

 private:
  struct Limits {
    double low, high;
    bool low_open, high_open;
    std::string text;
  };
  void check_values(const po::variables_map& vm) const;
  std::map<std::string, Limits> limits_;
  std::set<std::string> signed_{"frame"};
  std::string tool_, usage_, summary_, example_;
  po::options_description tool_options_{"Options"};
  int min_inputs_ = 0, max_inputs_ = 0;
  bool needs_output_ = false;
  CommonOptions common_;
};

// Runs `body` and turns exceptions into messages and exit status (1 data, 2 usage).
int run_tool(const char* tool, const std::function<int()>& body);

// The checks of Cli::check_output for a path given any other way (`inputs`: the input files).
void check_output_path(const std::string& path, const std::string& option,
                       const std::vector<std::string>& inputs);

// A boost::any option value as text (provenance, messages).
std::string any_to_string(const boost::any& v);

// Library versions for --version.
std::string library_versions();

// Parses "a,b,c" into numbers; throws UsageError naming the option.
std::vector<double> parse_list(const std::string& text, const std::string& option);

// Common value checks that name the option in the message.
void require_positive(double value, const std::string& option);
void require_range(double value, double lo, double hi, const std::string& option);

}  // namespace filmdem
