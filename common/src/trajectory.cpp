#include "filmdem/trajectory.hpp"

#include "filmdem/error.hpp"
#include "filmdem/h5.hpp"

namespace filmdem {

TrajectoryWriter::TrajectoryWriter(const std::string& path, const Film& f)
    : w_(std::make_unique<h5::Writer>(path)) {
  h5::Writer& w = *w_;
  write_header_and_box(w, f);
  const std::string g = "/particles/all";
  const hsize_t n = f.size();
  w.write(g + "/radius", f.radius.data(), {n}, "m");
  w.write(g + "/aggregate", f.aggregate.data(), {n});
  w.write(g + "/id", f.id.data(), {n});
  for (const char* e : {"position", "velocity"}) {
    const std::string eg = g + "/" + e;
    w.create_extendible(eg + "/step", H5T_STD_I64LE, {});
    w.create_extendible(eg + "/time", H5T_IEEE_F64LE, {}, "s");
    w.create_extendible(eg + "/value", H5T_IEEE_F64LE, {n, 3}, e[0] == 'p' ? "m" : "m s-1");
  }
}

TrajectoryWriter::~TrajectoryWriter() = default;

void TrajectoryWriter::append(std::int64_t step, double time, const std::vector<Vec3>& x,
                              const std::vector<Vec3>& v) {
  const std::string g = "/particles/all";
  for (const char* e : {"position", "velocity"}) {
    const std::string eg = g + "/" + e;
    w_->append(eg + "/step", H5T_NATIVE_INT64, &step);
    w_->append(eg + "/time", H5T_NATIVE_DOUBLE, &time);
    w_->append(eg + "/value", H5T_NATIVE_DOUBLE, (e[0] == 'p' ? x : v).data()->data());
  }
  ++frames_;
}

void TrajectoryWriter::finish(const std::vector<ProvenanceEntry>& chain) {
  write_provenance(*w_, chain);
  w_->commit();
}

void TrajectoryWriter::finish_as(const std::string& path,
                                 const std::vector<ProvenanceEntry>& chain) {
  w_->retarget(path);
  finish(chain);
}

void join_trajectories(const std::vector<std::string>& parts, const std::string& path,
                       const std::vector<ProvenanceEntry>& chain) {
  if (parts.empty()) throw UsageError("join_trajectories: no parts");
  ReadOptions first;
  first.frame = 0;
  TrajectoryWriter out(path, read_film(parts.front(), first));
  const std::string g = "/particles/all";
  for (const std::string& part : parts) {
    const h5::Reader r(part);
    const auto steps = r.read_int(g + "/position/step", 1);
    const auto times = r.read_double(g + "/position/time", 1);
    if (times.size() != steps.size()) r.fail(g + "/position/time", "length differs from step");
    std::vector<Vec3> x, v;
    for (hsize_t k = 0; k < steps.size(); ++k) {
      for (auto [name, into] : {std::pair{"position", &x}, std::pair{"velocity", &v}}) {
        const auto flat = r.read_double_slice(g + "/" + name + "/value", 2, k);
        into->resize(flat.size() / 3);
        for (std::size_t i = 0; i < into->size(); ++i)
          (*into)[i] = Vec3(flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]);
      }
      out.append(steps[k], times[k], x, v);
    }
  }
  out.finish(chain);
}

}  // namespace filmdem
