#include "filmdem/peer_formats.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <map>
#include <memory>
#include <sstream>

#include "filmdem/error.hpp"
#include "filmdem/text_formats.hpp"
#include "filmdem/text_input.hpp"

namespace filmdem {
namespace {

std::vector<std::string> words(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> out;
  for (std::string t; in >> t;) out.push_back(t);
  return out;
}

bool number(const std::string& s, double& v) {
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end != s.c_str() && *end == '\0' && std::isfinite(v);
}

bool integer(const std::string& s, long long& v) {
  char* end = nullptr;
  v = std::strtoll(s.c_str(), &end, 10);
  return end != s.c_str() && *end == '\0';
}

std::unique_ptr<TextInput> open(const std::string& path, const std::vector<char>* stdin_bytes) {
  if (path == "-" && stdin_bytes) return std::make_unique<TextInput>(*stdin_bytes, "<stdin>");
  return std::make_unique<TextInput>(path);
}

// The length of a LAMMPS units style, m (dump ITEM: UNITS).
bool units_length(const std::string& style, double& scale) {
  static const std::map<std::string, double> m = {{"si", 1.0},
                                                  {"cgs", 1e-2},
                                                  {"micro", 1e-6},
                                                  {"nano", 1e-9},
                                                  {"metal", 1e-10},
                                                  {"real", 1e-10},
                                                  {"electron", 0.52917721067e-10}};
  auto it = m.find(style);
  if (it == m.end()) return false;
  scale = it->second;
  return true;
}

// Wraps x into [lo, lo + L) along a periodic axis (unwrapped coordinates, images).
double wrap(double x, double lo, double L) {
  double u = std::fmod(x - lo, L);
  if (u < 0) u += L;
  if (u >= L) u = 0;
  return lo + u;
}

}  // namespace

std::string detect_format(const std::string& head) {
  if (head.compare(0, 8, "\x89HDF\r\n\x1a\n") == 0) return "film";
  std::istringstream in(head);
  std::string line;
  int nonblank = 0;
  bool first = true;
  while (std::getline(in, line) && nonblank < 12) {
    const auto w = words(line.substr(0, line.find('#')));
    if (first) {
      first = false;
      if (line.rfind("ITEM:", 0) == 0) return "dump";
      continue;  // a data file's first line is its title, whatever it says
    }
    if (w.empty()) continue;
    ++nonblank;
    long long n;
    if (w.size() == 2 && w[1] == "atoms" && integer(w[0], n)) return "lammps";
    if (w.size() == 4 && w[2] == "xlo" && w[3] == "xhi") return "lammps";
  }
  return "text";
}

Film read_lammps_dump(const std::string& path, const DumpReadOptions& opt,
                      const std::vector<char>* stdin_bytes) {
  auto in = open(path, stdin_bytes);
  const std::string& where = in->name();
  std::deque<Film> kept;  // the last |frame| frames (or the frame asked for)
  long frames = 0;
  std::string line;
  auto fail = [&](const std::string& what) {
    throw DataError(where + ": line " + std::to_string(in->line_number()) + ": " + what);
  };
  auto next = [&]() {
    if (!in->getline(line)) fail("unexpected end of file");
    return words(line);
  };
  double scale = opt.length_scale;
  long long step = 0;
  double time = 0;
  bool have_line = in->getline(line);
  while (have_line) {
    auto w = words(line);
    if (w.empty()) {
      have_line = in->getline(line);
      continue;
    }
    if (w.size() < 2 || w[0] != "ITEM:") fail("expected an ITEM: line, found '" + line + "'");
    const std::string item = line.substr(line.find(':') + 1);
    if (w[1] == "TIMESTEP") {
      auto v = next();
      if (v.size() != 1 || !integer(v[0], step)) fail("TIMESTEP: expected one integer");
    } else if (w[1] == "TIME") {
      auto v = next();
      if (v.size() != 1 || !number(v[0], time)) fail("TIME: expected one number");
    } else if (w[1] == "UNITS") {
      auto v = next();
      double s;
      if (v.size() == 1 && !opt.length_scale_given) {
        if (!units_length(v[0], s)) fail("UNITS: unknown units style '" + v[0] + "'");
        scale = s;
      }
    } else if (w[1] == "NUMBER" && w.size() >= 4) {
      // The rest of the frame follows: NUMBER OF ATOMS, BOX BOUNDS, ATOMS.
      const auto count_line = next();
      long long n;
      if (count_line.size() != 1 || !integer(count_line[0], n) || n < 0)
        fail("NUMBER OF ATOMS: expected a count");
      auto b = next();
      if (b.size() < 3 || b[0] != "ITEM:" || b[1] != "BOX" || b[2] != "BOUNDS")
        fail("expected ITEM: BOX BOUNDS after the atom count");
      const bool triclinic = b.size() >= 6 && b[3] == "xy";
      const std::size_t flags_at = triclinic ? 6 : 3;
      Film f;
      f.step = step;
      f.time = time;
      for (int k = 0; k < 3; ++k) {
        auto r = next();
        double lo, hi, tilt = 0;
        if (r.size() < 2 || !number(r[0], lo) || !number(r[1], hi) || !(hi > lo))
          fail("BOX BOUNDS: expected 'lo hi' with hi > lo");
        if (triclinic && (r.size() < 3 || !number(r[2], tilt)))
          fail("BOX BOUNDS: expected a tilt factor");
        if (tilt != 0)
          fail("BOX BOUNDS: a triclinic box (tilt " + r[2] +
               ") cannot be a film box; films are orthogonal");
        f.box.offset[k] = lo * scale;
        f.box.edges[k] = (hi - lo) * scale;
        const std::string flag = b.size() > flags_at + k ? b[flags_at + k] : "pp";
        f.box.periodic[k] = flag == "pp";
      }
      auto head = next();
      if (head.size() < 3 || head[0] != "ITEM:" || head[1] != "ATOMS")
        fail("expected ITEM: ATOMS with column names");
      std::map<std::string, int> col;
      for (std::size_t k = 2; k < head.size(); ++k) col[head[k]] = static_cast<int>(k - 2);
      auto find = [&](std::initializer_list<const char*> names) {
        for (const char* nm : names)
          if (auto it = col.find(nm); it != col.end()) return it->second;
        return -1;
      };
      int cpos[3], mode[3];  // mode 0 plain, 1 scaled, 2 unwrapped, 3 scaled unwrapped
      const char* axes[3][4] = {
          {"x", "xs", "xu", "xsu"}, {"y", "ys", "yu", "ysu"}, {"z", "zs", "zu", "zsu"}};
      for (int k = 0; k < 3; ++k) {
        cpos[k] = -1;
        for (int m = 0; m < 4 && cpos[k] < 0; ++m)
          if (auto it = col.find(axes[k][m]); it != col.end()) {
            cpos[k] = it->second;
            mode[k] = m;
          }
        if (cpos[k] < 0)
          fail(std::string("ITEM: ATOMS: no ") + axes[k][0] + " column (x, xs, xu or xsu)");
      }
      const int cid = find({"id"}), crad = find({"radius"}), cdia = find({"diameter"});
      int cagg = -1;
      if (!opt.aggregate_column.empty()) {
        cagg = find({opt.aggregate_column.c_str()});
        if (cagg < 0) fail("ITEM: ATOMS: no column '" + opt.aggregate_column + "'");
      } else {
        cagg = find({"mol", "molecule"});
        for (const auto& [name, k] : col)
          if (cagg < 0 && (name.rfind("c_", 0) == 0 || name.rfind("f_", 0) == 0) &&
              name.find("clust") != std::string::npos)
            cagg = k;
      }
      if (crad < 0 && cdia < 0 && !(opt.radius > 0))
        fail("ITEM: ATOMS: no radius or diameter column; give the radius with --radius");
      const int cv[3] = {find({"vx"}), find({"vy"}), find({"vz"})};
      const int cw[3] = {find({"omegax"}), find({"omegay"}), find({"omegaz"})};
      const bool vel = cv[0] >= 0 && cv[1] >= 0 && cv[2] >= 0;
      const bool omg = cw[0] >= 0 && cw[1] >= 0 && cw[2] >= 0;
      const std::size_t ncol = head.size() - 2;
      for (long long a = 0; a < n; ++a) {
        auto r = next();
        if (r.size() < ncol)
          fail("ATOMS: " + std::to_string(r.size()) + " values, the header names " +
               std::to_string(ncol));
        auto val = [&](int c, const char* what) {
          double v;
          if (!number(r[static_cast<std::size_t>(c)], v))
            fail(std::string("ATOMS: ") + what + ": '" + r[static_cast<std::size_t>(c)] +
                 "' is not a finite number");
          return v;
        };
        Vec3 p;
        for (int k = 0; k < 3; ++k) {
          const double v = val(cpos[k], axes[k][mode[k]]);
          const double x = (mode[k] % 2 == 1) ? f.box.offset[k] + v * f.box.edges[k] : v * scale;
          p[k] = f.box.periodic[k] ? wrap(x, f.box.offset[k], f.box.edges[k]) : x;
        }
        f.position.push_back(p);
        const double radius = crad >= 0   ? val(crad, "radius") * scale
                              : cdia >= 0 ? 0.5 * val(cdia, "diameter") * scale
                                          : opt.radius;
        if (!(radius > 0)) fail("ATOMS: atom " + r[cid >= 0 ? cid : 0] + ": radius must be > 0");
        f.radius.push_back(radius);
        long long id = static_cast<long long>(f.size()), agg;
        if (cid >= 0 && !integer(r[static_cast<std::size_t>(cid)], id))
          fail("ATOMS: id '" + r[static_cast<std::size_t>(cid)] + "' is not an integer");
        f.id.push_back(id);
        if (cagg >= 0) {
          const std::string& s = r[static_cast<std::size_t>(cagg)];
          double dv;
          if (!integer(s, agg)) {
            if (!number(s, dv) || dv != std::floor(dv))
              fail("ATOMS: aggregate label '" + s + "' is not an integer");
            agg = static_cast<long long>(dv);
          }
          f.aggregate.push_back(agg);
        } else {
          f.aggregate.push_back(id);
        }
        if (vel) f.velocity.emplace_back(val(cv[0], "vx"), val(cv[1], "vy"), val(cv[2], "vz"));
        if (vel) f.velocity.back() *= scale;
        if (omg)
          f.angular_velocity.emplace_back(val(cw[0], "omegax"), val(cw[1], "omegay"),
                                          val(cw[2], "omegaz"));
      }
      if (vel && !omg) f.angular_velocity.assign(f.size(), Vec3::Zero());
      if (omg && !vel) f.velocity.assign(f.size(), Vec3::Zero());
      if (opt.frame >= 0) {
        if (frames == opt.frame) return f;
      } else {
        kept.push_back(std::move(f));
        if (static_cast<long>(kept.size()) > -opt.frame) kept.pop_front();
      }
      ++frames;
      time = 0;
    } else {
      fail("unknown item '" + item + "'");
    }
    have_line = in->getline(line);
  }
  if (frames == 0) throw DataError(where + ": no frame (ITEM: NUMBER OF ATOMS ...) found");
  if (opt.frame >= 0 || static_cast<long>(kept.size()) < -opt.frame)
    throw DataError(where + ": --frame " + std::to_string(opt.frame) + ": the dump has " +
                    std::to_string(frames) + " frames");
  return std::move(kept.front());
}

namespace {

// The fields of an Atoms line after id and type, by name: diameter, density, x, y, z, mol, q.
std::vector<std::string> atom_fields(const std::string& style, const std::string& where) {
  auto w = words(style);
  auto one = [&](const std::string& s, bool hybrid) -> std::vector<std::string> {
    if (s == "sphere" || s == "granular")
      return hybrid ? std::vector<std::string>{"diameter", "density"}
                    : std::vector<std::string>{"diameter", "density", "x", "y", "z"};
    if (s == "bpm/sphere")
      return hybrid ? std::vector<std::string>{"mol", "diameter", "density"}
                    : std::vector<std::string>{"mol", "diameter", "density", "x", "y", "z"};
    if (hybrid && (s == "bond" || s == "angle" || s == "molecular")) return {"mol"};
    if (hybrid && s == "full") return {"mol", "q"};
    if (hybrid && s == "charge") return {"q"};
    throw DataError(where + ": Atoms: atom style '" + s +
                    "' not supported (sphere, granular, bpm/sphere, or hybrid of sphere or "
                    "granular with bond, angle, molecular, full or charge)");
  };
  if (w.empty()) return {};
  if (w[0] != "hybrid") return one(w[0], false);
  std::vector<std::string> f = {"x", "y", "z"};
  for (std::size_t k = 1; k < w.size(); ++k) {
    auto s = one(w[k], true);
    f.insert(f.end(), s.begin(), s.end());
  }
  return f;
}

bool has(const std::vector<std::string>& v, const char* s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

}  // namespace

Film read_lammps_data(const std::string& path, const DataReadOptions& opt,
                      const std::vector<char>* stdin_bytes) {
  auto in = open(path, stdin_bytes);
  const std::string& where = in->name();
  const double s = opt.length_scale;
  Film f;
  long long natoms = -1;
  double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  bool bounds[3] = {false, false, false};
  std::string line;
  in->getline(line);  // the title
  std::map<long long, std::size_t> index_of;
  bool atoms_seen = false;
  auto fail = [&](const std::string& what) {
    throw DataError(where + ": line " + std::to_string(in->line_number()) + ": " + what);
  };
  auto next_row = [&](std::vector<std::string>& a) {
    while (in->getline(line)) {
      a = words(line.substr(0, line.find('#')));
      if (!a.empty()) return true;
    }
    return false;
  };
  while (in->getline(line)) {
    const auto hash = line.find('#');
    const auto t = words(line.substr(0, hash));
    if (t.empty()) continue;
    long long count;
    if (t.size() == 2 && t[1] == "atoms" && integer(t[0], count)) natoms = count;
    const char* axes[3] = {"xlo", "ylo", "zlo"};
    for (int k = 0; k < 3; ++k)
      if (t.size() == 4 && t[2] == axes[k]) {
        if (!number(t[0], lo[k]) || !number(t[1], hi[k]) || !(hi[k] > lo[k]))
          fail(std::string(axes[k]) + ": expected 'lo hi' with hi > lo");
        bounds[k] = true;
      }
    if (t.size() == 6 && t[3] == "xy") {
      double a, b, c;
      if (!number(t[0], a) || !number(t[1], b) || !number(t[2], c) || a != 0 || b != 0 || c != 0)
        fail("xy xz yz: a triclinic box cannot be a film box; films are orthogonal");
    }
    if (t[0] == "Atoms") {
      if (natoms < 0) fail("Atoms: the header has no 'N atoms' line");
      std::string style = opt.atom_style;
      if (style.empty() && hash != std::string::npos) style = line.substr(hash + 1);
      std::vector<std::string> fields = atom_fields(style, where);
      std::vector<std::string> a;
      std::vector<std::vector<std::string>> rows;
      rows.reserve(static_cast<std::size_t>(natoms));
      for (long long k = 0; k < natoms; ++k) {
        if (!next_row(a))
          fail("Atoms: expected " + std::to_string(natoms) + " atoms, found " + std::to_string(k));
        rows.push_back(a);
      }
      if (rows.empty()) fail("Atoms: no atoms");
      const std::size_t ncol = rows[0].size();
      // No style named (LIGGGHTS writes none; LAMMPS 2021 writes "hybrid" alone): from the
      // column count, image flags allowed: 7 -> sphere, 8 -> sphere with a molecule ID (x y z
      // first, as hybrid styles put them), the molecule before or after the sphere fields by
      // which of the two is an integer in every row.
      const bool bare_hybrid = words(style).size() == 1 && words(style)[0] == "hybrid";
      if (fields.empty() || bare_hybrid) {
        const std::size_t n = (ncol == 10 || ncol == 11) ? ncol - 3 : ncol;
        if (n == 7)
          fields = bare_hybrid ? std::vector<std::string>{"x", "y", "z", "diameter", "density"}
                               : std::vector<std::string>{"diameter", "density", "x", "y", "z"};
        else if (n == 8) {
          bool last_int = true, first_int = true;
          long long v;
          for (const auto& r : rows) {
            last_int = last_int && integer(r[7], v);
            first_int = first_int && integer(r[5], v);
          }
          fields = (!last_int && first_int)
                       ? std::vector<std::string>{"x", "y", "z", "mol", "diameter", "density"}
                       : std::vector<std::string>{"x", "y", "z", "diameter", "density", "mol"};
        } else {
          fail("Atoms: cannot tell the atom style from " + std::to_string(ncol) +
               " columns; give it with --atom-style");
        }
      }
      const std::size_t need = fields.size() + 2;
      const bool mol = has(fields, "mol");
      auto at = [&](const char* name) {
        return static_cast<std::size_t>(std::find(fields.begin(), fields.end(), name) -
                                        fields.begin()) +
               2;
      };
      const std::size_t cx = at("x"), cy = at("y"), cz = at("z"), cd = at("diameter"),
                        cm = mol ? at("mol") : 0;
      for (const auto& r : rows) {
        if (r.size() != need && r.size() != need + 3)
          fail("Atoms: atom " + r[0] + ": " + std::to_string(r.size()) + " columns, style '" +
               (style.empty() ? "from the column count" : style) + "' has " + std::to_string(need) +
               " (+3 image flags)");
        long long id, agg = 0;
        if (!integer(r[0], id)) fail("Atoms: atom ID '" + r[0] + "' is not an integer");
        if (mol && !integer(r[cm], agg))
          fail("Atoms: atom " + r[0] + ": molecule ID '" + r[cm] + "' is not an integer");
        double x, y, z, d;
        if (!number(r[cx], x) || !number(r[cy], y) || !number(r[cz], z) || !number(r[cd], d))
          fail("Atoms: atom " + r[0] + ": position or diameter is not a finite number");
        if (!(d > 0)) fail("Atoms: atom " + r[0] + ": diameter must be > 0");
        if (index_of.count(id)) fail("Atoms: atom ID " + r[0] + " appears twice");
        index_of[id] = f.size();
        f.id.push_back(id);
        f.aggregate.push_back(mol ? agg : id);
        f.radius.push_back(0.5 * d * s);
        f.position.emplace_back(x * s, y * s, z * s);
      }
      atoms_seen = true;
    } else if (t[0] == "Velocities") {
      if (!atoms_seen) fail("Velocities: before the Atoms section");
      f.velocity.assign(f.size(), Vec3::Zero());
      f.angular_velocity.assign(f.size(), Vec3::Zero());
      std::vector<std::string> a;
      for (long long k = 0; k < natoms; ++k) {
        if (!next_row(a)) fail("Velocities: expected " + std::to_string(natoms) + " lines");
        long long id;
        double v[6] = {0, 0, 0, 0, 0, 0};
        bool ok = a.size() >= 4 && integer(a[0], id) && index_of.count(id);
        for (std::size_t c = 1; ok && c < std::min<std::size_t>(a.size(), 7); ++c)
          ok = number(a[c], v[c - 1]);
        if (!ok) fail("Velocities: bad line '" + line + "'");
        const std::size_t i = index_of[id];
        f.velocity[i] = Vec3(v[0], v[1], v[2]) * s;
        if (a.size() >= 7) f.angular_velocity[i] = Vec3(v[3], v[4], v[5]);
      }
    }
  }
  if (!atoms_seen) throw DataError(where + ": no Atoms section found");
  for (int k = 0; k < 3; ++k) {
    if (!bounds[k])
      throw DataError(where + ": header: missing '" + std::string(1, "xyz"[k]) + "lo " +
                      std::string(1, "xyz"[k]) + "hi' line");
    f.box.offset[k] = lo[k] * s;
    f.box.edges[k] = (hi[k] - lo[k]) * s;
  }
  // Data files do not say which axes are periodic (the input script does): a film's default.
  f.box.periodic = {true, true, false};
  return f;
}

void write_lammps_data(const std::string& path, const Film& f, const DataWriteOptions& o) {
  const std::vector<std::string> fields = atom_fields(o.atom_style, "--atom-style");
  if (!has(fields, "diameter"))
    throw UsageError("--atom-style '" + o.atom_style + "' has no diameter (sphere or granular)");
  if (!(o.density > 0)) throw UsageError("--density must be > 0");
  const double s = o.length_scale;
  std::ostringstream out;
  out.precision(17);
  out << (o.title.empty() ? "LAMMPS data file written by filmdem" : o.title) << "\n\n"
      << f.size() << " atoms\n1 atom types\n\n";
  const char* axes[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k)
    out << f.box.offset[k] / s << " " << (f.box.offset[k] + f.box.edges[k]) / s << " " << axes[k]
        << "lo " << axes[k] << "hi\n";
  out << "\nAtoms # " << o.atom_style << "\n\n";
  for (std::size_t i = 0; i < f.size(); ++i) {
    out << f.id[i] << " 1";
    const double d = 2 * (f.radius[i] + o.radius_shift);
    if (!(d > 0))
      throw UsageError("--radius-shift leaves particle " + std::to_string(i) +
                       " without a positive radius");
    for (const auto& name : fields) {
      out << " ";
      if (name == "x" || name == "y" || name == "z")
        out << f.position[i][name[0] - 'x'] / s;
      else if (name == "diameter")
        out << d / s;
      else if (name == "density")
        out << o.density;
      else if (name == "mol")
        out << f.aggregate[i];
      else
        out << 0;  // charge
    }
    out << "\n";
  }
  if (!f.velocity.empty()) {
    out << "\nVelocities\n\n";
    for (std::size_t i = 0; i < f.size(); ++i) {
      const Vec3 v = f.velocity[i] / s;
      const Vec3 w = f.angular_velocity.empty() ? Vec3::Zero() : f.angular_velocity[i];
      out << f.id[i] << " " << v.x() << " " << v.y() << " " << v.z() << " " << w.x() << " " << w.y()
          << " " << w.z() << "\n";
    }
  }
  write_text_atomic(path, out.str());
}

}  // namespace filmdem
