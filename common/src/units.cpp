#include "filmdem/units.hpp"

#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <stdexcept>

namespace filmdem::units {
namespace {

struct Base {
  double scale;
  Dimension dim;
};

// Base symbols and their SI scale; "g" is the gram so that "kg" comes out right with the prefix.
const std::map<std::string, Base>& bases() {
  static const std::map<std::string, Base> table = {
      {"m", {1.0, {1, 0, 0}}},          {"s", {1.0, {0, 0, 1}}},    {"g", {1e-3, {0, 1, 0}}},
      {"N", {1.0, {1, 1, -2}}},         {"Pa", {1.0, {-1, 1, -2}}}, {"J", {1.0, {2, 1, -2}}},
      {"Angstrom", {1e-10, {1, 0, 0}}}, {"A", {1e-10, {1, 0, 0}}},  {"rad", {1.0, {0, 0, 0}}},
      {"1", {1.0, {0, 0, 0}}},
  };
  return table;
}

const std::map<char, double>& prefixes() {
  static const std::map<char, double> table = {{'f', 1e-15}, {'p', 1e-12}, {'n', 1e-9},
                                               {'u', 1e-6},  {'m', 1e-3},  {'c', 1e-2},
                                               {'k', 1e3},   {'M', 1e6},   {'G', 1e9}};
  return table;
}

Base parse_symbol(const std::string& sym, const std::string& whole) {
  auto it = bases().find(sym);
  if (it != bases().end()) return it->second;
  if (sym.size() > 1) {
    auto p = prefixes().find(sym[0]);
    auto b = bases().find(sym.substr(1));
    if (p != prefixes().end() && b != bases().end() && b->first != "Angstrom" && b->first != "A")
      return {p->second * b->second.scale, b->second.dim};
  }
  throw std::invalid_argument("unknown unit '" + whole + "'");
}

Base parse(const std::string& unit) {
  Base total{1.0, {}};
  std::istringstream in(unit);
  std::string factor;
  while (in >> factor) {
    std::size_t k = factor.size();
    while (k > 0 &&
           (std::isdigit(static_cast<unsigned char>(factor[k - 1])) || factor[k - 1] == '-'))
      --k;
    int power = 1;
    if (k < factor.size()) power = std::stoi(factor.substr(k));
    if (k == 0) {
      if (factor == "1") continue;
      throw std::invalid_argument("unknown unit '" + unit + "'");
    }
    const Base b = parse_symbol(factor.substr(0, k), unit);
    total.scale *= std::pow(b.scale, power);
    total.dim.length += power * b.dim.length;
    total.dim.mass += power * b.dim.mass;
    total.dim.time += power * b.dim.time;
  }
  return total;
}

}  // namespace

double to_si(const std::string& unit) {
  return parse(unit).scale;
}
Dimension dimension(const std::string& unit) {
  return parse(unit).dim;
}

}  // namespace filmdem::units

namespace filmdem {

namespace {
std::string scaled(double v, double unit, const char* name) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.4g %s", v / unit, name);
  return buf;
}
}  // namespace

std::string length_text(double m) {
  const double a = std::fabs(m);
  if (!std::isfinite(m)) return std::to_string(m) + " m";
  if (a == 0) return "0 m";
  if (a < 1e-6) return scaled(m, 1e-9, "nm");
  if (a < 1e-3) return scaled(m, 1e-6, "um");
  if (a < 1) return scaled(m, 1e-3, "mm");
  return scaled(m, 1, "m");
}

std::string pressure_text(double pa) {
  const double a = std::fabs(pa);
  if (!std::isfinite(pa)) return std::to_string(pa) + " Pa";
  if (a >= 1e5) return scaled(pa, 1e6, "MPa");
  if (a >= 1e2) return scaled(pa, 1e3, "kPa");
  return scaled(pa, 1, "Pa");
}

}  // namespace filmdem
