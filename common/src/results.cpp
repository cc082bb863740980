#include "filmdem/results.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <sstream>

#include "filmdem/error.hpp"
#include "filmdem/h5.hpp"

namespace filmdem {
namespace {
std::string number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}
std::string quoted(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}
}  // namespace

std::string results_tsv(const Results& r) {
  std::ostringstream head, row;
  bool first = true;
  for (const auto& [k, v] : r.labels) {
    head << (first ? "" : "\t") << k;
    row << (first ? "" : "\t") << v;
    first = false;
  }
  for (const auto& s : r.scalars) {
    head << (first ? "" : "\t") << s.key;
    row << (first ? "" : "\t") << number(s.value);
    first = false;
  }
  return head.str() + "\n" + row.str() + "\n";
}

std::string results_json(const Results& r, bool with_arrays) {
  std::ostringstream o;
  o << "{";
  bool first = true;
  for (const auto& [k, v] : r.labels) {
    o << (first ? "" : ", ") << quoted(k) << ": " << quoted(v);
    first = false;
  }
  for (const auto& s : r.scalars) {
    o << (first ? "" : ", ") << quoted(s.key) << ": " << number(s.value);
    first = false;
  }
  if (with_arrays)
    for (const auto& a : r.arrays) {
      o << (first ? "" : ", ") << quoted(a.key) << ": [";
      for (std::size_t i = 0; i < a.values.size(); ++i) o << (i ? ", " : "") << number(a.values[i]);
      o << "]";
      first = false;
    }
  o << "}\n";
  return o.str();
}

void write_results(const std::string& path, const Results& r,
                   const std::vector<ProvenanceEntry>& chain) {
  h5::Writer w(path);
  w.group("/results");
  for (const auto& [k, v] : r.labels) w.attr("/results", k, v);
  for (const auto& s : r.scalars) w.write("/results/" + s.key, &s.value, {}, s.unit);
  for (const auto& a : r.arrays)
    w.write("/results/" + a.key, a.values.data(), {a.values.size()}, a.unit);
  write_provenance(w, chain);
  w.commit();
}

}  // namespace filmdem

namespace filmdem {

void print_table(const std::string& text, const std::string& output) {
  std::ostream& out = output == "-" ? std::cerr : std::cout;
  errno = 0;
  out << text;
  out.flush();
  // A redirected stdout on a full disk fails here, not silently at exit.
  if (!out)
    throw DataError(std::string(output == "-" ? "<stderr>" : "<stdout>") +
                    ": write failed: " + std::strerror(errno != 0 ? errno : EIO));
}

}  // namespace filmdem
