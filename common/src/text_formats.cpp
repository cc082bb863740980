#include "filmdem/text_formats.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <sstream>

#include "filmdem/error.hpp"
#include "filmdem/h5.hpp"
#include "filmdem/text_input.hpp"

namespace filmdem {
namespace {

std::vector<std::string> tokens(const std::string& line) {
  std::string s = line;
  for (char& c : s)
    if (c == ',' || c == '\t' || c == ';') c = ' ';
  std::istringstream in(s);
  std::vector<std::string> out;
  std::string t;
  while (in >> t) out.push_back(t);
  return out;
}

bool to_double(const std::string& s, double& v) {
  char* end = nullptr;
  errno = 0;
  v = std::strtod(s.c_str(), &end);
  return end && *end == '\0' && end != s.c_str() && errno == 0;
}

void bounding_box(Film& f) {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::max()), hi = -lo;
  for (std::size_t i = 0; i < f.size(); ++i) {
    lo = lo.cwiseMin(f.position[i] - Vec3::Constant(f.radius[i]));
    hi = hi.cwiseMax(f.position[i] + Vec3::Constant(f.radius[i]));
  }
  if (f.size() == 0) lo = hi = Vec3::Zero();
  f.box.offset = lo;
  f.box.edges = hi - lo;
  f.box.periodic = {false, false, false};
}

}  // namespace

std::array<bool, 3> parse_boundary(const std::string& text) {
  auto t = tokens(text);
  if (t.size() != 3)
    throw UsageError("--boundary needs three entries, e.g. periodic,periodic,none");
  std::array<bool, 3> p{};
  for (int k = 0; k < 3; ++k) {
    if (t[k] == "periodic" || t[k] == "p")
      p[k] = true;
    else if (t[k] != "none" && t[k] != "n")
      throw UsageError("--boundary: '" + t[k] + "' is neither periodic nor none");
  }
  return p;
}

Film read_sphere_list(const std::string& path, const SphereListOptions& opt,
                      const std::vector<char>* stdin_bytes) {
  const std::string where = path == "-" ? "<stdin>" : path;
  int cx = -1, cy = -1, cz = -1, cr = -1, cd = -1, ca = -1, ci = -1;
  for (int k = 0; k < static_cast<int>(opt.columns.size()); ++k) {
    const auto& c = opt.columns[k];
    int* slot = c == "x"           ? &cx
                : c == "y"         ? &cy
                : c == "z"         ? &cz
                : c == "r"         ? &cr
                : c == "d"         ? &cd
                : c == "aggregate" ? &ca
                : c == "id"        ? &ci
                                   : nullptr;
    if (!slot && c != "skip") throw UsageError("--columns: unknown column '" + c + "'");
    if (slot) *slot = k;
  }
  if (cx < 0 || cy < 0 || cz < 0 || (cr < 0 && cd < 0))
    throw UsageError("--columns must name x, y, z and r or d");
  const int required = std::max({cx, cy, cz, cr, cd});
  std::unique_ptr<TextInput> in = path == "-" && stdin_bytes
                                      ? std::make_unique<TextInput>(*stdin_bytes, where)
                                      : std::make_unique<TextInput>(path);
  Film f;
  std::string line;
  bool seen_data = false;
  while (in->getline(line)) {
    const long lineno = in->line_number();
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    auto t = tokens(line);
    if (t.empty()) continue;
    double first;
    if (!seen_data && !to_double(t[0], first)) continue;  // header line
    seen_data = true;
    const std::string at = where + ": line " + std::to_string(lineno) + ": ";
    if (static_cast<int>(t.size()) <= required)
      throw DataError(at + "expected at least " + std::to_string(required + 1) + " columns");
    auto num = [&](int col, const char* name) {
      double v;
      if (!to_double(t[col], v) || !std::isfinite(v))
        throw DataError(at + name + ": '" + t[col] + "' is not a finite number");
      return v;
    };
    Vec3 p(num(cx, "x"), num(cy, "y"), num(cz, "z"));
    double r = cr >= 0 ? num(cr, "r") : 0.5 * num(cd, "d");
    r = r * opt.length_scale + opt.radius_shift;
    if (!(r > 0)) throw DataError(at + "radius: must be > 0");
    f.position.push_back(p * opt.length_scale);
    f.radius.push_back(r);
    const auto idx = static_cast<std::int64_t>(f.position.size());
    f.aggregate.push_back(ca >= 0 && ca < static_cast<int>(t.size())
                              ? static_cast<std::int64_t>(num(ca, "aggregate"))
                              : idx - 1);
    f.id.push_back(ci >= 0 ? static_cast<std::int64_t>(num(ci, "id")) : idx);
  }
  if (f.size() == 0) throw DataError(where + ": no spheres found");
  bounding_box(f);
  return f;
}

void write_text_atomic(const std::string& path, const std::string& content) {
  if (path == "-") {
    std::cout << content;
    std::cout.flush();
    if (!std::cout) throw DataError(std::string("<stdout>: write failed: ") + std::strerror(errno));
    return;
  }
  const std::string tmp = path + ".tmp." + std::to_string(getpid());
  // stdio keeps errno of the failing write or close (a full disk: ENOSPC), named in the message.
  std::FILE* out = std::fopen(tmp.c_str(), "w");
  if (out == nullptr) throw DataError(path + ": cannot create: " + std::strerror(errno));
  errno = 0;
  const bool written = std::fwrite(content.data(), 1, content.size(), out) == content.size() &&
                       std::fflush(out) == 0;
  const int write_errno = errno;
  const bool closed = std::fclose(out) == 0;
  if (!written || !closed) {
    const int e = !written ? write_errno : errno;
    std::remove(tmp.c_str());
    throw DataError(path + ": cannot write: " + std::strerror(e != 0 ? e : EIO));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw DataError(path + ": cannot move output into place: " + std::strerror(errno));
  }
}

void write_xyz(const std::string& path, const Film& f, double s, const std::string& unit) {
  std::ostringstream o;
  o.precision(9);
  o << f.size() << "\n";
  const Vec3 e = f.box.edges / s, off = f.box.offset / s;
  o << "Lattice=\"" << e[0] << " 0 0 0 " << e[1] << " 0 0 0 " << e[2] << "\" Origin=\"" << off[0]
    << " " << off[1] << " " << off[2] << "\" pbc=\"" << (f.box.periodic[0] ? "T" : "F") << " "
    << (f.box.periodic[1] ? "T" : "F") << " " << (f.box.periodic[2] ? "T" : "F")
    << "\" Properties=species:S:1:pos:R:3:radius:R:1:aggregate:I:1:id:I:1 unit=" << unit
    << " time=" << f.time << "\n";
  for (std::size_t i = 0; i < f.size(); ++i)
    o << "Ti " << f.position[i][0] / s << " " << f.position[i][1] / s << " " << f.position[i][2] / s
      << " " << f.radius[i] / s << " " << f.aggregate[i] << " " << f.id[i] << "\n";
  write_text_atomic(path, o.str());
}

void write_xdmf(const std::string& xmf_path, const std::string& h5_path) {
  h5::Reader r(h5_path);
  const std::string g = "/particles/all";
  const auto dims = r.shape(g + "/position/value");
  if (dims.size() != 3) r.fail(g + "/position/value", "expected [T][N][3]");
  const auto frames = dims[0], n = dims[1];
  std::vector<double> times = r.exists(g + "/position/time")
                                  ? r.read_double(g + "/position/time", 1)
                                  : std::vector<double>(frames, 0.0);
  // The sidecar refers to the HDF5 file by its name relative to the sidecar's folder.
  std::string ref = h5_path;
  const auto slash = ref.find_last_of('/');
  const std::string xdir = xmf_path.substr(0, xmf_path.find_last_of('/') + 1);
  if (slash != std::string::npos && h5_path.substr(0, slash + 1) == xdir)
    ref = h5_path.substr(slash + 1);
  std::ostringstream o;
  o << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
    << "<Xdmf Version=\"2.0\">\n <Domain>\n"
    << "  <Grid Name=\"film\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (hsize_t t = 0; t < frames; ++t) {
    o << "   <Grid Name=\"frame" << t << "\" GridType=\"Uniform\">\n"
      << "    <Time Value=\"" << times[t] << "\"/>\n"
      << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\"/>\n"
      << "    <Geometry GeometryType=\"XYZ\">\n"
      << "     <DataItem ItemType=\"HyperSlab\" Dimensions=\"1 " << n
      << " 3\" Type=\"HyperSlab\">\n"
      << "      <DataItem Dimensions=\"3 3\" Format=\"XML\">" << t << " 0 0 1 1 1 1 " << n
      << " 3</DataItem>\n"
      << "      <DataItem Dimensions=\"" << frames << " " << n
      << " 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << ref << ":" << g
      << "/position/value</DataItem>\n"
      << "     </DataItem>\n    </Geometry>\n"
      << "    <Attribute Name=\"radius\" AttributeType=\"Scalar\" Center=\"Node\">\n"
      << "     <DataItem Dimensions=\"" << n << "\" NumberType=\"Float\" Precision=\"8\" "
      << "Format=\"HDF\">" << ref << ":" << g << "/radius</DataItem>\n    </Attribute>\n"
      << "    <Attribute Name=\"aggregate\" AttributeType=\"Scalar\" Center=\"Node\">\n"
      << "     <DataItem Dimensions=\"" << n << "\" NumberType=\"Int\" Precision=\"8\" "
      << "Format=\"HDF\">" << ref << ":" << g << "/aggregate</DataItem>\n    </Attribute>\n"
      << "   </Grid>\n";
  }
  o << "  </Grid>\n </Domain>\n</Xdmf>\n";
  write_text_atomic(xmf_path, o.str());
}

}  // namespace filmdem
