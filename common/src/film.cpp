#include "filmdem/film.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <unordered_map>

#include "filmdem/error.hpp"
#include "filmdem/h5.hpp"
#include "filmdem/units.hpp"
#include "filmdem/version.hpp"

namespace filmdem {

std::string utc_now() {
  std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

double sphere_volume(const Film& film) {
  double v = 0;
  for (double r : film.radius) v += 4.0 / 3.0 * M_PI * r * r * r;
  return v;
}

void Film::validate(const std::string& where) const {
  const std::size_t n = position.size();
  auto need = [&](std::size_t got, const char* name) {
    if (got != n)
      throw DataError(where + ": " + name + ": has " + std::to_string(got) + " entries, expected " +
                      std::to_string(n));
  };
  need(radius.size(), "radius");
  need(aggregate.size(), "aggregate");
  need(id.size(), "id");
  if (!velocity.empty()) need(velocity.size(), "velocity");
  if (!angular_velocity.empty()) need(angular_velocity.size(), "angular_velocity");
  if (!orientation.empty()) need(orientation.size(), "orientation");
  for (std::size_t i = 0; i < n; ++i) {
    if (!position[i].allFinite())
      throw DataError(where + ": position: non-finite coordinate at particle " + std::to_string(i));
    if (!(radius[i] > 0) || !std::isfinite(radius[i]))
      throw DataError(where + ": radius: radius <= 0 or not finite at particle " +
                      std::to_string(i));
  }
  for (int k = 0; k < 3; ++k) {
    if (!std::isfinite(box.edges[k]) || box.edges[k] < 0 || (box.periodic[k] && box.edges[k] <= 0))
      throw DataError(where + ": box/edges: invalid edge length in dimension " +
                      std::string(1, "xyz"[k]));
    if (!std::isfinite(box.offset[k]))
      throw DataError(where + ": box/offset: NaN or infinite value in dimension " +
                      std::string(1, "xyz"[k]));
  }
  // A sphere wider than a periodic edge overlaps its own image: no tool can make sense of it.
  for (std::size_t i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k)
      if (box.periodic[k] && 2 * radius[i] > box.edges[k])
        throw DataError(where + ": radius: particle " + std::to_string(i) + " has a diameter of " +
                        length_text(2 * radius[i]) + ", wider than the periodic box (" +
                        length_text(box.edges[k]) + " along " + std::string(1, "xyz"[k]) + ")");
  std::unordered_map<std::uint64_t, std::size_t> seen;
  seen.reserve(bridges.size());
  for (std::size_t b = 0; b < bridges.size(); ++b) {
    const auto& br = bridges[b];
    const std::string which = "connectivity/sinter_bridges: bridge " + std::to_string(b) + " (" +
                              std::to_string(br.i) + ", " + std::to_string(br.j) + ")";
    if (br.i < 0 || br.j < 0 || br.i >= static_cast<std::int64_t>(n) ||
        br.j >= static_cast<std::int64_t>(n))
      throw DataError(where + ": " + which + " has a particle index out of range [0, " +
                      std::to_string(n) + ")");
    if (br.i == br.j)
      throw DataError(where + ": " + which + " joins particle " + std::to_string(br.i) +
                      " to itself");
    const auto lo = static_cast<std::uint64_t>(std::min(br.i, br.j)),
               hi = static_cast<std::uint64_t>(std::max(br.i, br.j));
    auto [it, fresh] = seen.emplace((lo << 32) | hi, b);
    if (!fresh)
      throw DataError(where + ": " + which + " duplicates bridge " + std::to_string(it->second) +
                      ": each pair of particles has at most one bridge");
  }
}

namespace {

const char* const kParticles = "/particles";

std::string pick_group(const h5::Reader& r, const std::string& wanted) {
  if (!wanted.empty()) {
    if (!r.is_group(std::string(kParticles) + "/" + wanted))
      r.fail(std::string(kParticles) + "/" + wanted, "missing particle group (see --group)");
    return wanted;
  }
  if (r.is_group("/particles/all")) return "all";
  auto groups = r.children(kParticles);
  if (groups.size() == 1) return groups[0];
  if (groups.empty()) r.fail(kParticles, "missing group (no particles in this file)");
  std::string list;
  for (auto& g : groups) list += " " + g;
  r.fail(kParticles, "several particle groups, choose one with --group:" + list);
}

// An H5MD element is either a plain dataset or a time-dependent group {step, time, value}.
struct Element {
  std::string value_path;
  bool time_dependent = false;
};

Element element(const h5::Reader& r, const std::string& path) {
  if (r.is_group(path)) return {path + "/value", true};
  return {path, false};
}

hsize_t frame_count(const h5::Reader& r, const Element& e) {
  if (!e.time_dependent) return 1;
  const auto dims = r.shape(e.value_path);
  if (dims.empty() || dims[0] == 0)
    r.fail(e.value_path, "wrong shape: a time series needs a leading frame dimension [T][...]");
  return dims[0];
}

std::vector<double> read_vectors(const h5::Reader& r, const Element& e, hsize_t frame, int width,
                                 std::size_t n, const char* dim_name, int L, int M, int T) {
  std::vector<hsize_t> dims;
  std::vector<double> v = e.time_dependent ? r.read_double_slice(e.value_path, 2, frame, &dims)
                                           : r.read_double(e.value_path, 2, &dims);
  if (dims[1] != static_cast<hsize_t>(width) || (n && dims[0] != n))
    r.fail(e.value_path, "wrong shape [" + std::to_string(dims[0]) + "][" +
                             std::to_string(dims[1]) + "] (expected [" +
                             (n ? std::to_string(n) : std::string("N")) + "][" +
                             std::to_string(width) + "])");
  const double s = r.unit_scale(e.value_path, dim_name, L, M, T);
  for (double& x : v) {
    if (!std::isfinite(x)) r.fail(e.value_path, "NaN or infinite value");
    x *= s;
  }
  return v;
}

template <class T>
std::vector<T> per_particle(const h5::Reader& r, const std::string& path, hsize_t frame,
                            std::size_t n) {
  const Element e = element(r, path);
  std::vector<hsize_t> dims;
  std::vector<T> v;
  if constexpr (std::is_same_v<T, double>) {
    v = e.time_dependent
            ? r.read_double_slice(e.value_path, 1, std::min(frame, frame_count(r, e) - 1), &dims)
            : r.read_double(e.value_path, 1, &dims);
  } else {
    v = e.time_dependent
            ? r.read_int_slice(e.value_path, 1, std::min(frame, frame_count(r, e) - 1), &dims)
            : r.read_int(e.value_path, 1, &dims);
  }
  if (dims[0] != n)
    r.fail(e.value_path,
           "wrong shape [" + std::to_string(dims[0]) + "] (expected [" + std::to_string(n) + "])");
  return v;
}

void read_box(const h5::Reader& r, const std::string& g, Film& f) {
  const std::string box = g + "/box";
  if (!r.is_group(box)) r.fail(box, "missing group");
  if (r.has_attr(box, "dimension")) {
    auto d = r.attr_ints(box, "dimension");
    if (d.size() != 1 || d[0] != 3) r.fail(box, "attribute 'dimension' must be 3");
  }
  auto boundary = r.attr_strings(box, "boundary");
  if (boundary.size() != 3) r.fail(box, "attribute 'boundary' must have 3 entries");
  for (int k = 0; k < 3; ++k) {
    if (boundary[k] == "periodic")
      f.box.periodic[k] = true;
    else if (boundary[k] == "none")
      f.box.periodic[k] = false;
    else
      r.fail(box, "attribute 'boundary' entry '" + boundary[k] + "' is not periodic or none");
  }
  const Element edges = element(r, box + "/edges");
  if (!r.exists(edges.value_path)) r.fail(box + "/edges", "missing dataset");
  std::vector<hsize_t> dims;
  std::vector<double> e =
      edges.time_dependent
          ? r.read_double_slice(edges.value_path, 1, frame_count(r, edges) - 1, &dims)
          : r.read_double(edges.value_path, 1, &dims);
  if (dims.size() != 1 || dims[0] != 3) r.fail(edges.value_path, "wrong shape (expected [3])");
  const double s = r.unit_scale(edges.value_path, "length", 1, 0, 0);
  for (int k = 0; k < 3; ++k) {
    if (!std::isfinite(e[k])) r.fail(edges.value_path, "NaN or infinite value");
    f.box.edges[k] = e[k] * s;
  }
  if (r.exists(box + "/offset")) {
    auto o = r.read_double(box + "/offset", 1, &dims);
    if (dims[0] != 3) r.fail(box + "/offset", "wrong shape (expected [3])");
    const double so = r.unit_scale(box + "/offset", "length", 1, 0, 0);
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(o[k])) r.fail(box + "/offset", "NaN or infinite value");
      f.box.offset[k] = o[k] * so;
    }
  }
}

void read_bridges(const h5::Reader& r, Film& f) {
  const std::string c = "/connectivity/sinter_bridges";
  if (!r.exists(c)) return;
  std::vector<hsize_t> dims;
  auto pairs = r.read_int(c, 2, &dims);
  if (dims[1] != 2) r.fail(c, "wrong shape (expected [M][2])");
  const std::size_t m = dims[0];
  const std::int64_t n = static_cast<std::int64_t>(f.size());
  const std::string s = "/connectivity/sinter_bridge_state";
  auto scalar = [&](const char* name, const char* dimn, int L, int M, int T) {
    const std::string p = s + "/" + name;
    auto v = r.read_double(p, 1, &dims);
    if (dims[0] != m) r.fail(p, "wrong shape (expected [" + std::to_string(m) + "])");
    const double sc = r.unit_scale(p, dimn, L, M, T);
    for (double& x : v) {
      if (!std::isfinite(x)) r.fail(p, "NaN or infinite value");
      x *= sc;
    }
    return v;
  };
  auto vec = [&](const char* name, const char* dimn, int L, int M, int T) {
    const std::string p = s + "/" + name;
    auto v = r.read_double(p, 2, &dims);
    if (dims[0] != m || dims[1] != 3)
      r.fail(p, "wrong shape (expected [" + std::to_string(m) + "][3])");
    const double sc = r.unit_scale(p, dimn, L, M, T);
    for (double& x : v) {
      if (!std::isfinite(x)) r.fail(p, "NaN or infinite value");
      x *= sc;
    }
    return v;
  };
  auto L0 = scalar("rest_length", "length", 1, 0, 0);
  auto RB = scalar("bridge_radius", "length", 1, 0, 0);
  auto Fn = vec("normal_force", "force", 1, 1, -2), Fs = vec("shear_force", "force", 1, 1, -2);
  auto Mt = vec("twist_moment", "moment", 2, 1, -2), Mb = vec("bend_moment", "moment", 2, 1, -2);
  auto tb = scalar("break_time", "time", 0, 0, 1);
  auto pb = vec("break_position", "length", 1, 0, 0);
  auto sb = scalar("break_sigma", "stress", -1, 1, -2),
       ub = scalar("break_tau", "stress", -1, 1, -2);
  auto st = r.read_int(s + "/status", 1, &dims);
  if (dims[0] != m) r.fail(s + "/status", "wrong shape");
  f.bridges.resize(m);
  for (std::size_t b = 0; b < m; ++b) {
    auto& br = f.bridges[b];
    br.i = pairs[2 * b];
    br.j = pairs[2 * b + 1];
    if (br.i < 0 || br.j < 0 || br.i >= n || br.j >= n)
      r.fail(c, "bridge " + std::to_string(b) + " (" + std::to_string(br.i) + ", " +
                    std::to_string(br.j) + ") has a particle index out of range [0, " +
                    std::to_string(n) + ")");
    if (!(L0[b] > 0)) r.fail(s + "/rest_length", "rest length <= 0 at bridge " + std::to_string(b));
    if (!(RB[b] > 0)) r.fail(s + "/bridge_radius", "radius <= 0 at bridge " + std::to_string(b));
    if (st[b] < 0 || st[b] > 2) r.fail(s + "/status", "status must be 0, 1 or 2");
    br.rest_length = L0[b];
    br.bridge_radius = RB[b];
    br.normal_force = Vec3(&Fn[3 * b]);
    br.shear_force = Vec3(&Fs[3 * b]);
    br.twist_moment = Vec3(&Mt[3 * b]);
    br.bend_moment = Vec3(&Mb[3 * b]);
    br.status = static_cast<BridgeStatus>(st[b]);
    br.break_time = tb[b];
    br.break_position = Vec3(&pb[3 * b]);
    br.break_sigma = sb[b];
    br.break_tau = ub[b];
  }
}

void read_observables(const h5::Reader& r, Film& f) {
  for (const auto& name : r.children("/observables")) {
    const std::string g = "/observables/" + name;
    if (!r.is_group(g) || !r.exists(g + "/value")) continue;
    if (r.shape(g + "/value").size() != 1) continue;  // only scalar series are kept
    TimeSeries ts;
    ts.value = r.read_double(g + "/value", 1);
    if (r.has_attr(g + "/value", "unit")) ts.unit = r.attr_string(g + "/value", "unit");
    if (r.exists(g + "/step")) ts.step = r.read_int(g + "/step", 1);
    if (r.exists(g + "/time")) ts.time = r.read_double(g + "/time", 1);
    ts.step.resize(ts.value.size(), 0);
    ts.time.resize(ts.value.size(), 0.0);
    f.observables[name] = std::move(ts);
  }
}

void read_provenance(const h5::Reader& r, Film& f) {
  for (const auto& name : r.children("/parameters/provenance")) {
    const std::string g = "/parameters/provenance/" + name;
    ProvenanceEntry e;
    auto str = [&](const char* a) {
      return r.has_attr(g, a) ? r.attr_string(g, a) : std::string();
    };
    e.tool = str("tool");
    e.version = str("version");
    e.command_line = str("command_line");
    e.start_time = str("start_time");
    e.end_time = str("end_time");
    if (r.has_attr(g, "seed")) e.seed = r.attr_ints(g, "seed").at(0);
    if (r.has_attr(g, "threads")) e.threads = r.attr_ints(g, "threads").at(0);
    if (r.has_attr(g, "inputs"))
      for (auto& in : r.attr_strings(g, "inputs"))
        if (!in.empty()) e.inputs.push_back(in);
    if (r.is_group(g + "/settings"))
      for (const auto& key : r.attr_names(g + "/settings"))
        e.settings[key] = r.attr_string(g + "/settings", key);
    f.provenance.push_back(std::move(e));
  }
}

void read_extras(const h5::Reader& r, Film& f) {
  for (const auto& name : r.children("/filmdem")) {
    const std::string p = "/filmdem/" + name;
    if (r.is_group(p)) continue;
    Film::Extra x;
    auto dims = r.shape(p);
    x.values = r.read_double(p, static_cast<int>(dims.size()));
    // The continuation data (forces, history, list positions) is never NaN in a sound file: a
    // NaN there would look like an unstable run later.
    for (double v : x.values)
      if (!std::isfinite(v)) r.fail(p, "NaN or infinite value (a damaged checkpoint?)");
    for (auto d : dims) x.dims.push_back(static_cast<std::int64_t>(d));
    if (r.has_attr(p, "unit")) x.unit = r.attr_string(p, "unit");
    f.extras[name] = std::move(x);
  }
}

}  // namespace

std::vector<ProvenanceEntry> read_provenance(const h5::Reader& r) {
  Film f;
  read_provenance(r, f);
  return f.provenance;
}

namespace {
Film read_film_from(const h5::Reader& r, const ReadOptions& opt);
}

Film read_film(const std::string& path, const ReadOptions& opt) {
  h5::Reader r(path);
  return read_film_from(r, opt);
}

Film read_film_image(const std::vector<char>& image, const std::string& name,
                     const ReadOptions& opt) {
  h5::Reader r(name, image);
  return read_film_from(r, opt);
}

namespace {
Film read_film_from(const h5::Reader& r, const ReadOptions& opt) {
  Film f;
  const std::string g = std::string(kParticles) + "/" + pick_group(r, opt.group);
  read_box(r, g, f);

  const Element pos = element(r, g + "/position");
  if (!r.exists(pos.value_path)) r.fail(g + "/position", "missing dataset");
  const long frames = static_cast<long>(frame_count(r, pos));
  long frame = opt.frame.value_or(-1);
  if (frame < 0) frame += frames;
  if (frame < 0 || frame >= frames)
    r.fail(pos.value_path, "frame " + std::to_string(opt.frame.value_or(-1)) + " out of range (" +
                               std::to_string(frames) + " frames)");
  const hsize_t fr = static_cast<hsize_t>(frame);
  auto xyz = read_vectors(r, pos, fr, 3, 0, "length", 1, 0, 0);
  const std::size_t n = xyz.size() / 3;
  f.position.resize(n);
  for (std::size_t i = 0; i < n; ++i) f.position[i] = Vec3(&xyz[3 * i]);
  if (pos.time_dependent) {
    const std::string base = g + "/position";
    if (r.exists(base + "/step") && r.shape(base + "/step").size() == 1)
      f.step = r.read_int(base + "/step", 1).at(fr);
    if (r.exists(base + "/time") && r.shape(base + "/time").size() == 1)
      f.time =
          r.read_double(base + "/time", 1).at(fr) * r.unit_scale(base + "/time", "time", 0, 0, 1);
  }

  if (r.exists(g + "/radius")) {
    f.radius = per_particle<double>(r, g + "/radius", fr, n);
    const Element re = element(r, g + "/radius");
    const double s = r.unit_scale(re.value_path, "length", 1, 0, 0);
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(f.radius[i])) r.fail(re.value_path, "NaN or infinite value");
      if (!(f.radius[i] > 0)) r.fail(re.value_path, "radius <= 0 at particle " + std::to_string(i));
      f.radius[i] *= s;
    }
  } else if (opt.radius) {
    if (!(*opt.radius > 0) || !std::isfinite(*opt.radius)) throw UsageError("--radius must be > 0");
    f.radius.assign(n, *opt.radius);
  } else {
    r.fail(g + "/radius", "missing dataset (give the radius with --radius)");
  }
  if (r.exists(g + "/aggregate")) {
    f.aggregate = per_particle<std::int64_t>(r, g + "/aggregate", fr, n);
  } else {
    f.aggregate.resize(n);
    for (std::size_t i = 0; i < n; ++i) f.aggregate[i] = static_cast<std::int64_t>(i);
  }
  if (r.exists(g + "/id")) {
    f.id = per_particle<std::int64_t>(r, g + "/id", fr, n);
  } else {
    f.id.resize(n);
    for (std::size_t i = 0; i < n; ++i) f.id[i] = static_cast<std::int64_t>(i) + 1;
  }
  auto optional_vectors = [&](const char* name, const char* dimn, int L, int T) {
    std::vector<Vec3> out;
    const Element e = element(r, g + "/" + name);
    if (!r.exists(e.value_path)) return out;
    if (e.time_dependent && static_cast<long>(frame_count(r, e)) != frames) return out;
    auto v = read_vectors(r, e, fr, 3, n, dimn, L, 0, T);
    out.resize(n);
    for (std::size_t i = 0; i < n; ++i) out[i] = Vec3(&v[3 * i]);
    return out;
  };
  f.velocity = optional_vectors("velocity", "velocity", 1, -1);
  f.angular_velocity = optional_vectors("angular_velocity", "angular velocity", 0, -1);
  {
    const Element e = element(r, g + "/orientation");
    if (r.exists(e.value_path) &&
        (!e.time_dependent || static_cast<long>(frame_count(r, e)) == frames)) {
      auto q = read_vectors(r, e, fr, 4, n, "dimensionless", 0, 0, 0);
      f.orientation.resize(n);
      for (std::size_t i = 0; i < n; ++i)
        f.orientation[i] = {q[4 * i], q[4 * i + 1], q[4 * i + 2], q[4 * i + 3]};
    }
  }

  // Particles must lie in the box along open dimensions (only checkable when the box origin is
  // recorded: H5MD itself stores edges only).
  if (r.exists(g + "/box/offset"))
    for (int k = 0; k < 3; ++k)
      if (!f.box.periodic[k] && f.box.edges[k] > 0)
        for (std::size_t i = 0; i < n; ++i) {
          const double x = f.position[i][k];
          if (x < f.box.offset[k] || x > f.box.offset[k] + f.box.edges[k])
            r.fail(pos.value_path, "particle " + std::to_string(i) +
                                       " lies outside the non-periodic box in dimension " +
                                       "xyz"[k]);
        }
  read_bridges(r, f);
  read_observables(r, f);
  read_provenance(r, f);
  read_extras(r, f);
  f.validate(r.path());
  return f;
}
}  // namespace

namespace {

void write_time_element(h5::Writer& w, const std::string& g, std::int64_t step, double time,
                        const double* data, const std::vector<hsize_t>& dims,
                        const std::string& unit) {
  w.write(g + "/step", &step, {1});
  w.write(g + "/time", &time, {1}, "s");
  std::vector<hsize_t> full{1};
  full.insert(full.end(), dims.begin(), dims.end());
  w.write(g + "/value", data, full, unit);
}

}  // namespace

void write_provenance(h5::Writer& w, const std::vector<ProvenanceEntry>& chain) {
  for (std::size_t k = 0; k < chain.size(); ++k) {
    const auto& e = chain[k];
    char idx[32];
    std::snprintf(idx, sizeof idx, "%04zu", k);
    const std::string pg = std::string("/parameters/provenance/") + idx;
    w.group(pg);
    w.attr(pg, "tool", e.tool);
    w.attr(pg, "version", e.version);
    w.attr(pg, "command_line", e.command_line);
    w.attr(pg, "start_time", e.start_time);
    w.attr(pg, "end_time", e.end_time);
    w.attr(pg, "seed", std::vector<std::int64_t>{e.seed});
    w.attr(pg, "threads", std::vector<std::int64_t>{e.threads});
    w.attr(pg, "inputs", e.inputs.empty() ? std::vector<std::string>{""} : e.inputs);
    w.group(pg + "/settings");
    for (const auto& [key, value] : e.settings) w.attr(pg + "/settings", key, value);
    // The latest settings of each tool, for quick inspection.
    const std::string tg = "/parameters/" + e.tool;
    w.group(tg);
    for (const auto& [key, value] : e.settings) w.attr(tg, key, value);
  }
}

void write_header_and_box(h5::Writer& w, const Film& f) {
  w.group("/h5md");
  w.attr("/h5md", "version", std::vector<std::int64_t>{1, 1});
  w.group("/h5md/author");
  w.attr("/h5md/author", "name", std::string("filmdem"));
  w.group("/h5md/creator");
  w.attr("/h5md/creator", "name", std::string("filmdem"));
  w.attr("/h5md/creator", "version", std::string(version_string));
  const std::string g = "/particles/all";
  w.group(g + "/box");
  w.attr(g + "/box", "dimension", std::vector<std::int64_t>{3});
  std::vector<std::string> boundary;
  for (bool p : f.box.periodic) boundary.push_back(p ? "periodic" : "none");
  w.attr(g + "/box", "boundary", boundary);
  w.write(g + "/box/edges", f.box.edges.data(), {3}, "m");
  w.write(g + "/box/offset", f.box.offset.data(), {3}, "m");
}

namespace {
void write_film_to(h5::Writer& w, const std::string& path, const Film& f);
}

void write_film(const std::string& path, const Film& f) {
  h5::Writer w(path);
  write_film_to(w, path, f);
  w.commit();
}

std::vector<char> film_image(const Film& f) {
  h5::Writer w("");
  write_film_to(w, "<image>", f);
  return w.commit_to_image();
}

namespace {
void write_film_to(h5::Writer& w, const std::string& path, const Film& f) {
  f.validate(path);
  // What the readers check (the file records the box origin): particles inside the box along
  // its open axes, so that no tool rejects the film this one writes.
  for (int k = 0; k < 3; ++k)
    if (!f.box.periodic[k] && f.box.edges[k] > 0)  // (edge 0: no box, e.g. aggregate libraries)
      for (std::size_t i = 0; i < f.size(); ++i) {
        const double x = f.position[i][k], lo = f.box.offset[k], hi = lo + f.box.edges[k];
        if (x < lo || x > hi)
          throw DataError(path + ": particle " + std::to_string(i) +
                          " lies outside the box along " + std::string(1, "xyz"[k]) + " (at " +
                          length_text(x) + ", the box " + length_text(lo) + " to " +
                          length_text(hi) +
                          "): give a box that holds the film, or make the axis periodic");
      }
  write_header_and_box(w, f);
  const std::string g = "/particles/all";
  const hsize_t n = f.size();

  write_time_element(w, g + "/position", f.step, f.time, f.position.data()->data(), {n, 3}, "m");
  if (!f.velocity.empty())
    write_time_element(w, g + "/velocity", f.step, f.time, f.velocity.data()->data(), {n, 3},
                       "m s-1");
  if (!f.angular_velocity.empty())
    write_time_element(w, g + "/angular_velocity", f.step, f.time,
                       f.angular_velocity.data()->data(), {n, 3}, "rad s-1");
  if (!f.orientation.empty())
    write_time_element(w, g + "/orientation", f.step, f.time, f.orientation.data()->data(), {n, 4},
                       "1");
  w.write(g + "/radius", f.radius.data(), {n}, "m");
  w.write(g + "/aggregate", f.aggregate.data(), {n});
  w.write(g + "/id", f.id.data(), {n});

  if (!f.bridges.empty()) {
    const hsize_t m = f.bridges.size();
    std::vector<std::int64_t> pairs(2 * m), status(m);
    std::vector<double> L0(m), RB(m), tb(m), sb(m), ub(m), Fn(3 * m), Fs(3 * m), Mt(3 * m),
        Mb(3 * m), pb(3 * m);
    for (hsize_t b = 0; b < m; ++b) {
      const auto& br = f.bridges[b];
      pairs[2 * b] = br.i;
      pairs[2 * b + 1] = br.j;
      status[b] = static_cast<std::int64_t>(br.status);
      L0[b] = br.rest_length;
      RB[b] = br.bridge_radius;
      tb[b] = br.break_time;
      sb[b] = br.break_sigma;
      ub[b] = br.break_tau;
      for (int k = 0; k < 3; ++k) {
        Fn[3 * b + k] = br.normal_force[k];
        Fs[3 * b + k] = br.shear_force[k];
        Mt[3 * b + k] = br.twist_moment[k];
        Mb[3 * b + k] = br.bend_moment[k];
        pb[3 * b + k] = br.break_position[k];
      }
    }
    w.write("/connectivity/sinter_bridges", pairs.data(), {m, 2});
    w.attr("/connectivity/sinter_bridges", "particles_group", g);
    const std::string s = "/connectivity/sinter_bridge_state";
    w.write(s + "/rest_length", L0.data(), {m}, "m");
    w.write(s + "/bridge_radius", RB.data(), {m}, "m");
    w.write(s + "/normal_force", Fn.data(), {m, 3}, "N");
    w.write(s + "/shear_force", Fs.data(), {m, 3}, "N");
    w.write(s + "/twist_moment", Mt.data(), {m, 3}, "N m");
    w.write(s + "/bend_moment", Mb.data(), {m, 3}, "N m");
    w.write(s + "/status", status.data(), {m});
    w.attr(s + "/status", "meaning", std::string("0 intact, 1 broken normal, 2 broken tangential"));
    w.write(s + "/break_time", tb.data(), {m}, "s");
    w.write(s + "/break_position", pb.data(), {m, 3}, "m");
    w.write(s + "/break_sigma", sb.data(), {m}, "Pa");
    w.write(s + "/break_tau", ub.data(), {m}, "Pa");
  }

  for (const auto& [name, ts] : f.observables) {
    const std::string og = "/observables/" + name;
    const hsize_t t = ts.value.size();
    w.write(og + "/step", ts.step.data(), {t});
    w.write(og + "/time", ts.time.data(), {t}, "s");
    w.write(og + "/value", ts.value.data(), {t}, ts.unit.empty() ? "1" : ts.unit);
  }

  write_provenance(w, f.provenance);

  for (const auto& [name, x] : f.extras) {
    std::vector<hsize_t> dims(x.dims.begin(), x.dims.end());
    w.write("/filmdem/" + name, x.values.data(), dims, x.unit.empty() ? "1" : x.unit);
  }
}
}  // namespace

}  // namespace filmdem
