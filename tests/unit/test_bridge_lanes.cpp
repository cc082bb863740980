// The bridge lanes (sinter_bridge_lanes.hpp) against the scalar bridge law (sinter_bridge_step,
// bridge_may_break and the loads as a bridge-at-a-time loop computes them): every output bit for
// bit, on random bridges in every break mode and both rotation measures, with the cases the law
// treats apart (no stored load, a stored load along the axis, whose projection is zero). The lanes
// run in the processor's vector clone here (FILMDEM_CPU_CLONES), so the test also compares vector
// lanes with scalar arithmetic.
#include <cstdint>

#include "cases.hpp"
#include "check.hpp"
#include "filmdem/dem/cpu_clones.hpp"
#include "filmdem/dem/sinter_bridge_lanes.hpp"

using check::same_bits;
using namespace filmdem;
using namespace filmdem::dem;
using Vec3 = Eigen::Vector3d;

namespace {

constexpr std::size_t lanes_size = 16;
using Lanes = SinterBridgeLanes<lanes_size>;

FILMDEM_CPU_CLONES void lanes_step(const SinterBridgeParams& p, Lanes& x, double dt) {
  sinter_bridge_lanes_step(p, x, dt);
}

struct Case {
  SinterBridge b;
  BridgeStiffness k;
  Vec3 d, dv, wi, wj;
  double Ri, Rj;
};

struct Outcome {
  SinterBridge b;
  Vec3 force, torque_i, torque_j;
  double tension;
  bool may_break;
};

// The scalar law, as the bridge loop computed it one bridge at a time.
Outcome scalar_step(const SinterBridgeParams& p, Case c, double dt) {
  const double r = c.d.norm();
  const Vec3 n = c.d / r;
  const double li = r * c.Ri / (c.Ri + c.Rj), lj = r - li;
  const Vec3 vrel = c.dv - (li * c.wi + lj * c.wj).cross(n);
  const double vn = vrel.dot(n);
  const Vec3 vt = vrel - vn * n;
  const Vec3 wrel = p.rotation == BridgeRotation::authors ? Vec3((c.Ri * c.wi - c.Rj * c.wj) / r)
                                                          : Vec3(c.wi - c.wj);
  sinter_bridge_step(c.k, c.b, n, r, vn, vt, wrel, dt);
  Outcome o;
  o.tension = c.k.normal * (r - c.b.rest_length);
  o.may_break = bridge_may_break(p, c.b, o.tension);
  o.force = c.b.normal_force + c.b.shear_force;
  const Vec3 moment = c.b.twist_moment + c.b.bend_moment;
  o.torque_i = moment + (-li * n).cross(c.b.shear_force);
  o.torque_j = -moment - (lj * n).cross(c.b.shear_force);
  o.b = c.b;
  return o;
}

}  // namespace

TEST(bridge_lanes_give_the_scalar_laws_bits) {
  check::Xorshift uniform(2024);
  auto direction = [&] { return uniform.direction(); };
  const double dt = 5e-13;
  long compared = 0, differing = 0, may = 0, kept_zero = 0, along_axis = 0;
  for (BridgeRotation rotation : {BridgeRotation::authors, BridgeRotation::potyondy_cundall})
    for (BreakMode mode : {BreakMode::magnitude, BreakMode::tension, BreakMode::signed_tension}) {
      SinterBridgeParams p;
      p.rotation = rotation;
      p.break_mode = mode;
      for (int batch = 0; batch < 200; ++batch) {
        Case cases[lanes_size];
        Lanes x;
        for (std::size_t m = 0; m < lanes_size; ++m) {
          Case& c = cases[m];
          const int t = batch * static_cast<int>(lanes_size) + static_cast<int>(m);
          c.Ri = (1 + 9 * uniform()) * 1e-9;
          c.Rj = (1 + 9 * uniform()) * 1e-9;
          // Every seventh bridge along z, with its stored tangential loads along z too: their
          // projection onto the plane normal to the axis is exactly zero.
          const bool axial = t % 7 == 0;
          const Vec3 axis = axial ? Vec3(0, 0, 1) : direction();
          c.b.rest_length = (0.9 + 0.2 * uniform()) * (c.Ri + c.Rj);
          c.d = (0.97 + 0.06 * uniform()) * c.b.rest_length * axis;
          c.b.bridge_radius = p.radius_factor * std::min(c.Ri, c.Rj);
          c.k = bridge_stiffness(p, c.b.bridge_radius, c.b.rest_length);
          c.dv = (uniform() * 20) * direction();
          c.wi = (uniform() * 2e9) * direction();
          c.wj = (uniform() * 2e9) * direction();
          const double R = c.b.bridge_radius, A = M_PI * R * R, I = 0.25 * M_PI * R * R * R * R;
          const double level = 3 * uniform() * uniform();  // of the strengths
          if (t % 5 != 0) {  // every fifth: no stored load yet (a new bridge)
            c.b.shear_force =
                level * uniform() * p.shear_strength * A * (axial ? axis : direction());
            c.b.bend_moment =
                level * uniform() * p.tensile_strength * I / R * (axial ? axis : direction());
            c.b.twist_moment = level * uniform() * p.shear_strength * 2 * I / R * axis;
          }
          c.b.normal_force = (uniform() - 0.5) * p.tensile_strength * A * axis;
          kept_zero += t % 5 == 0;
          along_axis += axial && t % 5 != 0;
          x.set_motion(m, c.d, c.dv, c.wi, c.wj, c.Ri, c.Rj);
          x.load(m, c.b, c.k);
        }
        lanes_step(p, x, dt);
        for (std::size_t m = 0; m < lanes_size; ++m) {
          const Outcome o = scalar_step(p, cases[m], dt);
          SinterBridge stored = cases[m].b;
          x.store(m, stored);
          const bool equal =
              same_bits(stored.normal_force, o.b.normal_force) &&
              same_bits(stored.shear_force, o.b.shear_force) &&
              same_bits(stored.twist_moment, o.b.twist_moment) &&
              same_bits(stored.bend_moment, o.b.bend_moment) && same_bits(x.force(m), o.force) &&
              same_bits(x.torque_i(m), o.torque_i) && same_bits(x.torque_j(m), o.torque_j) &&
              same_bits(x.tension[m], o.tension) && (x.may_break[m] != 0) == o.may_break;
          ++compared;
          differing += !equal;
          may += o.may_break;
        }
      }
    }
  CHECK_EQ(differing, 0L);
  CHECK_EQ(compared, 6L * 200 * static_cast<long>(lanes_size));
  // Both outcomes of the break bound, and both special cases, occur.
  CHECK(may > compared / 20 && may < compared - compared / 20);
  CHECK(kept_zero > 1000 && along_axis > 500);
}

TEST(bridge_lanes_pad_is_finite) {
  // A padded lane (the batch's end, a broken bridge) computes finite values: no lane of a batch
  // slows the others with NaN or infinity.
  Lanes x;
  for (std::size_t m = 0; m < lanes_size; ++m) x.pad(m);
  lanes_step(SinterBridgeParams{}, x, 5e-13);
  for (std::size_t m = 0; m < lanes_size; ++m) {
    CHECK(x.force(m).allFinite() && x.torque_i(m).allFinite() && x.torque_j(m).allFinite());
    CHECK(std::isfinite(x.tension[m]) && x.may_break[m] == 0);
  }
}
