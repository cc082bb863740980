#include "filmdem/dem/protocol.hpp"

#include <algorithm>
#include <boost/program_options.hpp>
#include <cmath>

#include "filmdem/cli.hpp"
#include "filmdem/error.hpp"
#include "filmdem/film_keys.hpp"
#include "filmdem/units.hpp"

namespace filmdem::dem {

namespace po = boost::program_options;

StageKind parse_stage(const std::string& name) {
  if (name == "run") return StageKind::run;
  if (name == "equilibrate") return StageKind::equilibrate;
  if (name == "compact") return StageKind::compact;
  if (name == "release") return StageKind::release;
  throw UsageError("unknown stage '" + name + "' (run, equilibrate, compact, release)");
}

const char* stage_name(StageKind k) {
  switch (k) {
    case StageKind::equilibrate:
      return "equilibrate";
    case StageKind::compact:
      return "compact";
    case StageKind::release:
      return "release";
    default:
      return "run";
  }
}

void ProtocolParams::add_options(po::options_description& d) {
  po::options_description s("Protocol (stages equilibrate, compact, release; SI units)");
  s.add_options()("ke-window", po::value(&ke_window)->default_value(ke_window),
                  "equilibrate: averaging window of the kinetic energy (s)")(
      "ke-tolerance", po::value(&ke_tolerance)->default_value(ke_tolerance),
      "equilibrate: steady when successive window means differ by this times the peak")(
      "wall-speed", po::value(&wall_speed)->default_value(wall_speed),
      "compact/release: upper wall speed (m/s)")(
      "target-pressure", po::value(&targets_text_),
      "compact: target pressure(s) on the upper wall (Pa), comma-separated; several targets "
      "are independent branches and -o must contain {p} (replaced by the pressure in MPa)")(
      "release-height", po::value(&release_height)->default_value(release_height),
      "release: rise of the wall above its turning point (m)")(
      "steady-time", po::value(&steady_time)->default_value(steady_time),
      "release: the film porosity must stay steady this long (s)")(
      "porosity-tolerance", po::value(&porosity_tolerance)->default_value(porosity_tolerance),
      "release: allowed variation of the film porosity over the steady time")(
      "max-time", po::value(&max_time)->default_value(0),
      "limit of simulated time for the stage (s); 0: the stage's default");
  d.add(s);
}

void ProtocolParams::resolve(StageKind kind) {
  require_positive(ke_window, "ke-window");
  require_positive(ke_tolerance, "ke-tolerance");
  require_positive(wall_speed, "wall-speed");
  require_positive(release_height, "release-height");
  require_positive(steady_time, "steady-time");
  require_positive(porosity_tolerance, "porosity-tolerance");
  if (!(max_time >= 0) || !std::isfinite(max_time))
    throw UsageError("--max-time must be >= 0 (0: stage default)");
  target_pressures.clear();
  if (!targets_text_.empty()) target_pressures = parse_list(targets_text_, "target-pressure");
  for (double p : target_pressures) require_positive(p, "target-pressure");
  if (kind == StageKind::compact && target_pressures.empty())
    throw UsageError("stage compact needs --target-pressure (Pa)");
  if (kind != StageKind::compact && !target_pressures.empty())
    throw UsageError("--target-pressure applies to stage compact only");
}

Film::Extra StageState::to_extra() const {
  Film::Extra x;
  x.unit = "1";
  x.values = {static_cast<double>(kind),
              static_cast<double>(start_step),
              start_time,
              target_pressure,
              static_cast<double>(phase),
              turning_point,
              hold_start,
              wall_velocity,
              static_cast<double>(converged)};
  x.dims = {static_cast<std::int64_t>(x.values.size())};
  return x;
}

bool StageState::from_film(const Film& film, StageState& s) {
  auto it = film.extras.find(key::stage_state);
  if (it == film.extras.end() || it->second.values.size() != 9) return false;
  const auto& v = it->second.values;
  for (double x : v)
    if (!std::isfinite(x)) throw DataError("/filmdem/stage_state: value is not finite");
  if (v[0] < 0 || v[0] > 3 || v[0] != std::floor(v[0]))
    throw DataError("/filmdem/stage_state: unknown stage code " + std::to_string(v[0]));
  s.kind = static_cast<StageKind>(static_cast<int>(v[0]));
  s.start_step = static_cast<long>(v[1]);
  s.start_time = v[2];
  s.target_pressure = v[3];
  s.phase = static_cast<int>(v[4]);
  s.turning_point = v[5];
  s.hold_start = v[6];
  s.wall_velocity = v[7];
  s.converged = static_cast<int>(v[8]);
  return true;
}

Scene stage_scene(Scene scene, StageKind kind) {
  if (kind != StageKind::run) scene.effects |= effect::walls;
  if (kind == StageKind::equilibrate) scene.effects |= effect::drag;
  return scene;
}

StageState begin_stage(Engine& e, StageKind kind, const ProtocolParams& p, double target) {
  StageState s;
  s.kind = kind;
  s.start_step = e.step_count();
  s.start_time = e.time();
  s.target_pressure = target;
  if (kind == StageKind::compact) {
    const double now = e.observe().pressure_upper;
    if (now >= target)
      throw DataError("compact: the film already presses on the upper wall with " +
                      pressure_text(now) + ", at or above the target " + pressure_text(target) +
                      " (is it compacted already, or are the walls from an earlier stage inside "
                      "it?)");
    e.set_wall_velocity(-p.wall_speed);
  }
  if (kind == StageKind::equilibrate) e.set_wall_velocity(0);
  if (kind == StageKind::release) {
    s.turning_point = e.upper_wall();
    e.set_wall_velocity(p.wall_speed);
  }
  return s;
}

void resume_stage(Engine& e, const StageState& s) {
  if (s.kind == StageKind::run) return;
  e.set_wall_velocity(s.wall_velocity);  // the wall heights come back with the engine state
}

namespace {
// Rows of a series recorded since `since` (time), as an index range.
std::size_t first_row_since(const TimeSeries& ts, double since) {
  return static_cast<std::size_t>(std::lower_bound(ts.time.begin(), ts.time.end(), since) -
                                  ts.time.begin());
}
}  // namespace

bool stage_done(Engine& e, StageState& s, const ProtocolParams& p, const Film& film,
                const Observables& o) {
  // Guard against round-off in recorded times: a row belongs to a window if it is within a
  // hundredth of a step of it.
  const double eps = 1e-3 * (o.time - s.start_time + 1e-30) /
                     static_cast<double>(std::max<long>(1, o.step - s.start_step));
  switch (s.kind) {
    case StageKind::compact:
      s.converged = o.pressure_upper >= s.target_pressure;
      return s.converged;
    case StageKind::equilibrate: {
      const double elapsed = o.time - s.start_time;
      if (elapsed + eps < 2 * p.ke_window) return false;
      const auto& ke = film.observables.at("kinetic_energy");
      const std::size_t a = first_row_since(ke, s.start_time - eps),
                        b = first_row_since(ke, o.time - 2 * p.ke_window + eps),
                        c = first_row_since(ke, o.time - p.ke_window + eps);
      double peak = 0, m1 = 0, m2 = 0;
      for (std::size_t r = a; r < ke.value.size(); ++r) peak = std::max(peak, ke.value[r]);
      for (std::size_t r = b; r < c; ++r) m1 += ke.value[r];
      for (std::size_t r = c; r < ke.value.size(); ++r) m2 += ke.value[r];
      if (c <= b || ke.value.size() <= c) return false;
      m1 /= static_cast<double>(c - b);
      m2 /= static_cast<double>(ke.value.size() - c);
      s.converged = std::fabs(m2 - m1) <= p.ke_tolerance * peak;
      return s.converged;
    }
    case StageKind::release: {
      if (s.phase == 0) {
        if (o.wall_upper < s.turning_point + p.release_height) return false;
        // The wall stops exactly at its target height (it overshoots by at most one interval).
        e.set_walls(e.lower_wall(), s.turning_point + p.release_height);
        e.set_wall_velocity(0);
        s.phase = 1;
        s.hold_start = o.time;
        return false;
      }
      if (o.time - s.hold_start + eps < p.steady_time) return false;
      const auto& phi = film.observables.at("porosity_film");
      double lo = 1e300, hi = -1e300;
      for (std::size_t r = first_row_since(phi, o.time - p.steady_time - eps); r < phi.value.size();
           ++r) {
        lo = std::min(lo, phi.value[r]);
        hi = std::max(hi, phi.value[r]);
      }
      s.converged = hi - lo <= p.porosity_tolerance;
      return s.converged;
    }
    default:
      return false;
  }
}

long stage_max_steps(const Engine& e, const Scene& scene, const StageState& s,
                     const ProtocolParams& p) {
  double t = p.max_time;
  if (t == 0) {
    if (s.kind == StageKind::equilibrate) t = 5e-6;
    // The wall reaches the lower wall: the time since the stage began plus the rest of the gap.
    if (s.kind == StageKind::compact)
      t = (e.time() - s.start_time) + (e.upper_wall() - e.lower_wall()) / p.wall_speed;
    if (s.kind == StageKind::release) t = p.release_height / p.wall_speed + 10 * p.steady_time;
  }
  return static_cast<long>(std::ceil(t / scene.dt));
}

}  // namespace filmdem::dem
