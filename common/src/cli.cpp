#include "filmdem/cli.hpp"

#include <H5public.h>
#include <omp.h>
#include <sys/stat.h>
#include <unistd.h>

#include <Eigen/Core>
#include <boost/version.hpp>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>

#include "filmdem/error.hpp"
#include "filmdem/h5.hpp"
#include "filmdem/version.hpp"

namespace filmdem {

Cli::Cli(std::string tool, std::string usage, std::string summary, std::string example)
    : tool_(std::move(tool)),
      usage_(std::move(usage)),
      summary_(std::move(summary)),
      example_(std::move(example)) {}

std::string library_versions() {
  unsigned maj = 0, min = 0, rel = 0;
  H5get_libversion(&maj, &min, &rel);
  std::ostringstream s;
  s << "HDF5 " << maj << "." << min << "." << rel << ", Eigen " << EIGEN_WORLD_VERSION << "."
    << EIGEN_MAJOR_VERSION << "." << EIGEN_MINOR_VERSION << ", Boost " << BOOST_VERSION / 100000
    << "." << BOOST_VERSION / 100 % 1000 << "." << BOOST_VERSION % 100 << ", OpenMP " << _OPENMP;
  return s.str();
}

po::variables_map Cli::parse(int argc, const char* const* argv) {
  po::options_description common("Common options");
  common.add_options()("help,h", "print this help and exit")(
      "version", "print the version and library versions and exit")(
      "config", po::value<std::string>(), "read options from an INI file (command line wins)")(
      "seed", po::value<std::int64_t>()->default_value(1), "random seed (>= 0)")(
      "threads", po::value<int>()->default_value(0), "OpenMP threads (0: OMP_NUM_THREADS or all)")(
      "quiet,q", po::bool_switch(), "no progress or summary on stderr")(
      "output,o", po::value<std::string>(), "output file ('-' is stdout)");
  po::options_description hidden;
  hidden.add_options()("input", po::value<std::vector<std::string>>(), "input files");
  po::options_description all;
  all.add(tool_options_).add(common).add(hidden);
  po::positional_options_description pos;
  pos.add("input", -1);

  std::ostringstream cmd;
  for (int i = 0; i < argc; ++i) cmd << (i ? " " : "") << argv[i];
  common_.command_line = cmd.str();
  common_.start_time = utc_now();

  po::variables_map vm;
  try {
    po::store(po::command_line_parser(argc, argv).options(all).positional(pos).run(), vm);
    if (vm.count("help")) {
      std::cout << "Usage: " << tool_ << " " << usage_ << "\n\n"
                << summary_ << "\n\nExample:\n  " << example_ << "\n\n"
                << tool_options_ << "\n"
                << common << "\nExit status: 0 success, 1 data or runtime error, 2 usage error.\n";
      std::exit(0);
    }
    if (vm.count("version")) {
      std::cout << tool_ << " (filmdem) " << version_string << "\n" << library_versions() << "\n";
      std::exit(0);
    }
    if (vm.count("config")) {
      const std::string file = vm["config"].as<std::string>();
      struct stat st {};
      if (stat(file.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
        throw UsageError("--config " + file + ": is a folder, not an INI file");
      std::ifstream in(file);
      if (!in) throw UsageError("--config " + file + ": cannot open: " + std::strerror(errno));
      po::options_description file_options;
      file_options.add(tool_options_);
      file_options.add_options()("seed", po::value<std::int64_t>())("threads", po::value<int>());
      try {
        po::store(po::parse_config_file(in, file_options), vm);
      } catch (const po::error& e) {
        throw UsageError(file + ": " + e.what());
      }
    }
    po::notify(vm);
  } catch (const po::error& e) {
    throw UsageError(e.what());
  }
  check_values(vm);
  if (vm.count("input")) common_.inputs = vm["input"].as<std::vector<std::string>>();
  const int n = static_cast<int>(common_.inputs.size());
  if (n < min_inputs_)
    throw UsageError(min_inputs_ == 1
                         ? "missing input file (use '-' for stdin)"
                         : "expected at least " + std::to_string(min_inputs_) + " input files");
  if (max_inputs_ >= 0 && n > max_inputs_)
    throw UsageError("too many input files (" + std::to_string(n) + "), expected at most " +
                     std::to_string(max_inputs_));
  if (vm.count("output")) {
    common_.output = vm["output"].as<std::string>();
    if (common_.output.empty()) throw UsageError("-o/--output: empty file name");
    check_output(common_.output, "-o");
  }
  if (needs_output_ && common_.output.empty()) throw UsageError("missing -o/--output");
  common_.seed = static_cast<std::uint64_t>(vm["seed"].as<std::int64_t>());
  common_.threads = vm["threads"].as<int>();
  if (common_.threads < 0) throw UsageError("--threads must be >= 0");
  if (common_.threads > 0) omp_set_num_threads(common_.threads);
  common_.quiet = vm["quiet"].as<bool>();
  return vm;
}

void Cli::check_values(const po::variables_map& vm) const {
  for (const auto& [key, value] : vm) {
    const boost::any& v = value.value();
    auto bad = [&](const std::string& why) { throw UsageError("--" + key + ": " + why); };
    if (auto d = boost::any_cast<double>(&v); d && !std::isfinite(*d))
      bad("must be a finite number (got " + any_to_string(v) + ")");
    long long n = 0;
    bool integral = true;
    if (auto i = boost::any_cast<int>(&v))
      n = *i;
    else if (auto l = boost::any_cast<long>(&v))
      n = *l;
    else if (auto ll = boost::any_cast<std::int64_t>(&v))
      n = *ll;
    else
      integral = false;
    // Counts, intervals, sizes and seeds are never negative; the few signed integers say so.
    if (integral && n < 0 && !signed_.count(key))
      bad("must be >= 0 (got " + std::to_string(n) + ")");
    if (auto it = limits_.find(key); it != limits_.end()) {
      double x;
      if (auto d = boost::any_cast<double>(&v))
        x = *d;
      else if (integral)
        x = static_cast<double>(n);
      else
        continue;
      const Limits& lim = it->second;
      const bool low_ok = lim.low_open ? x > lim.low : x >= lim.low;
      const bool high_ok = lim.high_open ? x < lim.high : x <= lim.high;
      if (!low_ok || !high_ok) bad("must " + lim.text + " (got " + any_to_string(v) + ")");
    }
  }
}

void Cli::at_least(const std::string& option, double low) {
  std::ostringstream t;
  t << "be >= " << low;
  limits_[option] = {low, 1e308, false, false, t.str()};
}

void Cli::positive(const std::string& option) {
  limits_[option] = {0, 1e308, true, false, "be > 0"};
}

void Cli::within(const std::string& option, double low, double high, bool low_open,
                 bool high_open) {
  std::ostringstream t;
  t << "lie in " << (low_open ? "(" : "[") << low << ", " << high << (high_open ? ")" : "]");
  limits_[option] = {low, high, low_open, high_open, t.str()};
}

std::string any_to_string(const boost::any& v) {
  std::ostringstream s;
  s.precision(15);
  if (auto str = boost::any_cast<std::string>(&v)) return *str;
  if (auto d = boost::any_cast<double>(&v))
    s << *d;
  else if (auto i = boost::any_cast<int>(&v))
    s << *i;
  else if (auto l = boost::any_cast<long>(&v))
    s << *l;
  else if (auto u = boost::any_cast<std::uint64_t>(&v))
    s << *u;
  else if (auto ll = boost::any_cast<std::int64_t>(&v))
    s << *ll;
  else if (auto b = boost::any_cast<bool>(&v))
    s << (*b ? "true" : "false");
  else if (auto list = boost::any_cast<std::vector<std::string>>(&v))
    for (std::size_t k = 0; k < list->size(); ++k) s << (k ? "," : "") << (*list)[k];
  else
    s << "?";
  return s.str();
}

ProvenanceEntry Cli::provenance(const po::variables_map& vm, bool uses_seed) const {
  ProvenanceEntry e;
  e.tool = tool_;
  e.version = version_string;
  e.command_line = common_.command_line;
  e.start_time = common_.start_time;
  e.end_time = utc_now();
  e.seed = uses_seed ? static_cast<std::int64_t>(common_.seed) : -1;
  e.threads = omp_get_max_threads();
  e.inputs = common_.inputs;
  for (const auto& [key, value] : vm) {
    if (key == "help" || key == "version" || key == "input" || key == "output" || key == "quiet")
      continue;
    e.settings[key] = any_to_string(value.value());
  }
  return e;
}

int run_tool(const char* tool, const std::function<int()>& body) {
  try {
    return body();
  } catch (const UsageError& e) {
    std::cerr << tool << ": " << e.what() << "\n(see '" << tool << " --help')\n";
    return 2;
  } catch (const Interrupted& e) {
    std::cerr << tool << ": " << e.what() << "\n";
    return 128 + e.signal;
  } catch (const DataError& e) {
    std::cerr << tool << ": error: " << e.what() << "\n";
    return 1;
  } catch (const std::bad_alloc&) {
    std::cerr << tool << ": error: out of memory\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << tool << ": error: " << e.what() << "\n";
    return 1;
  }
}

std::vector<double> parse_list(const std::string& text, const std::string& option) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw UsageError("--" + option + ": '" + item + "' is not a number");
    }
    if (!std::isfinite(v.back())) throw UsageError("--" + option + ": value is not finite");
  }
  if (v.empty()) throw UsageError("--" + option + ": empty list");
  return v;
}

void require_positive(double value, const std::string& option) {
  if (!(value > 0) || !std::isfinite(value))
    throw UsageError("--" + option + " must be a positive number (got " + std::to_string(value) +
                     ")");
}

void require_range(double value, double lo, double hi, const std::string& option) {
  if (!(value > lo && value < hi))
    throw UsageError("--" + option + " must lie in (" + std::to_string(lo) + ", " +
                     std::to_string(hi) + "), got " + std::to_string(value));
}

}  // namespace filmdem

namespace filmdem {

void check_output_path(const std::string& path, const std::string& option,
                       const std::vector<std::string>& inputs) {
  if (path == "-") return;
  if (path.empty()) throw UsageError(option + ": empty file name");
  const auto slash = path.find_last_of('/');
  const std::string folder =
      slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  struct stat st {};
  if (stat(folder.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
    throw UsageError(option + " " + path + ": the folder " + folder + " does not exist");
  if (access(folder.c_str(), W_OK) != 0)
    throw UsageError(option + " " + path + ": the folder " + folder + " is not writable");
  struct stat out {};
  if (stat(path.c_str(), &out) != 0) return;  // a new file
  if (S_ISDIR(out.st_mode)) throw UsageError(option + " " + path + ": is a folder");
  for (const auto& in : inputs) {
    struct stat is {};
    if (in != "-" && stat(in.c_str(), &is) == 0 && is.st_dev == out.st_dev &&
        is.st_ino == out.st_ino)
      throw UsageError(option + " " + path +
                       ": is the input file; writing it would replace the input (choose another "
                       "name)");
  }
}

void Cli::check_output(const std::string& path, const std::string& option) const {
  check_output_path(path, option, common_.inputs);
  if (path != "-") h5::remove_stale_temporaries(path);
}

}  // namespace filmdem
