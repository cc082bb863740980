#pragma once
// The pair loop's terms (pair_terms.hpp) for a batch of list entries at once, in
// structure-of-arrays form, as the bridge lanes do for the bridges (sinter_bridge_lanes.hpp):
// the entries' geometry, velocities and slip gathered into one array per field, every term of E
// computed for every lane in one loop without branches, which the compiler vectorises, and each
// pair's outcome (in range, touching) applied by selects. Within a lane the operations and their
// order are those of PairTerms::evaluate_range / evaluate_contact and the pair loop (each term's
// header: tabulated adhesion, Hertz, normal damping, sliding friction, rolling resistance), with
// Eigen's left-to-right order of a dot product's and a squared length's terms and the loads
// summed from zero as PairLoad's are: the same bits (tests/unit/test_pair_lanes.cpp compares the
// two on random pairs for twelve subsets of the terms).
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "filmdem/dem/pair_terms.hpp"

namespace filmdem::dem {

template <std::size_t Lanes>
struct PairLanes {
  static constexpr std::size_t size = Lanes;
  // In.
  alignas(64) double dx[Lanes], dy[Lanes], dz[Lanes];     // x_i - x_j, minimum image, m
  alignas(64) double radius_i[Lanes], radius_j[Lanes];    // nominal radii, m
  alignas(64) double contact_i[Lanes], contact_j[Lanes];  // contact radii R', m
  alignas(64) double hertz_constant[Lanes];               // the pair's C (hertz_repulsion.hpp)
  alignas(64) std::int64_t table_row[Lanes];              // first table value of the pair
  alignas(64) double dvx[Lanes], dvy[Lanes], dvz[Lanes];  // v_i - v_j, m/s
  alignas(64) double wix[Lanes], wiy[Lanes], wiz[Lanes];  // spin of i, rad/s
  alignas(64) double wjx[Lanes], wjy[Lanes], wjz[Lanes];  // spin of j, rad/s
  alignas(64) double slipx[Lanes], slipy[Lanes], slipz[Lanes];  // sliding friction's history
  // Out: the pair's force on i, its torques on i and j, whether it lies within range and whether
  // its contact spheres touch (1 or 0), its centre distance, and the slip to keep.
  alignas(64) double fx[Lanes], fy[Lanes], fz[Lanes];
  alignas(64) double tix[Lanes], tiy[Lanes], tiz[Lanes];
  alignas(64) double tjx[Lanes], tjy[Lanes], tjz[Lanes];
  alignas(64) std::int64_t in_range[Lanes], touching[Lanes];
  alignas(64) double r[Lanes];

  void set_pair(std::size_t m, const Eigen::Vector3d& d, double ri, double rj, double rci,
                double rcj, double constant, std::int64_t row) {
    dx[m] = d.x(), dy[m] = d.y(), dz[m] = d.z();
    radius_i[m] = ri, radius_j[m] = rj, contact_i[m] = rci, contact_j[m] = rcj;
    hertz_constant[m] = constant;
    table_row[m] = row;
  }
  void set_motion(std::size_t m, const Eigen::Vector3d& dv, const Eigen::Vector3d& wi,
                  const Eigen::Vector3d& wj) {
    dvx[m] = dv.x(), dvy[m] = dv.y(), dvz[m] = dv.z();
    wix[m] = wi.x(), wiy[m] = wi.y(), wiz[m] = wi.z();
    wjx[m] = wj.x(), wjy[m] = wj.y(), wjz[m] = wj.z();
  }
  void clear_motion(std::size_t m) {
    dvx[m] = dvy[m] = dvz[m] = wix[m] = wiy[m] = wiz[m] = wjx[m] = wjy[m] = wjz[m] = 0.0;
  }
  void set_slip(std::size_t m, const double* h) {
    slipx[m] = h[0], slipy[m] = h[1], slipz[m] = h[2];
  }
  void clear_slip(std::size_t m) { slipx[m] = slipy[m] = slipz[m] = 0.0; }
  // A lane without an entry (the batch's end): a pair far apart.
  void pad(std::size_t m) {
    set_pair(m, Eigen::Vector3d(1, 0, 0), 1e-9, 1e-9, 1e-9, 1e-9, 0.0, 0);
    clear_motion(m);
    clear_slip(m);
  }
  Eigen::Vector3d force(std::size_t m) const { return {fx[m], fy[m], fz[m]}; }
  Eigen::Vector3d torque_i(std::size_t m) const { return {tix[m], tiy[m], tiz[m]}; }
  Eigen::Vector3d torque_j(std::size_t m) const { return {tjx[m], tjy[m], tjz[m]}; }
};

// One evaluation of every lane: the pair loop's range test (list cut-off: the nominal radii plus
// `cut_extra`, at least the contact radii), the range terms of E, and in contact its contact
// terms. A term's choice of terms is by E (compile time), a pair's outcome by selects.
template <unsigned E, std::size_t Lanes>
[[gnu::always_inline]] inline void pair_lanes_step(const PairTerms::Params& params,
                                                   const PairSetup& setup,
                                                   const AdhesionTable::Lookup& table,
                                                   double cut_extra, PairLanes<Lanes>& x) {
  constexpr bool adhesion = (E & PairTerms::bits<TabulatedAdhesion>()) != 0;
  constexpr bool hertz = (E & PairTerms::bits<HertzRepulsion>()) != 0;
  constexpr bool damping = (E & PairTerms::bits<NormalDamping>()) != 0;
  constexpr bool sliding = (E & PairTerms::bits<SlidingFriction>()) != 0;
  constexpr bool rolling = (E & PairTerms::bits<RollingResistance>()) != 0;
  constexpr bool uses_velocity = damping || sliding, uses_area = sliding || rolling;
  const double damping_coefficient =
      std::get<PairTerms::index_of<NormalDamping>()>(params).coefficient;
  const SlidingParams& sp = std::get<PairTerms::index_of<SlidingFriction>()>(params);
  const RollingParams& rp = std::get<PairTerms::index_of<RollingResistance>()>(params);
  const double shear_strength = sp.shear_strength, slip_length = sp.slip_length;
  const double rolling_strength = rp.rolling_strength, w0 = rp.regularisation;
  const double dt = setup.dt, shift = setup.lever_arm_shift;
  const double* const values = table.values;
  const double s_min = table.s_min, inv_ds = table.inv_ds;
  const double last = table.points - 1;
#pragma omp simd
  for (std::size_t m = 0; m < Lanes; ++m) {
    const double dx = x.dx[m], dy = x.dy[m], dz = x.dz[m];
    const double r2 = dx * dx + dy * dy + dz * dz;
    const double ri = x.radius_i[m], rj = x.radius_j[m];
    const double rci = x.contact_i[m], rcj = x.contact_j[m];
    const double contact = rci + rcj;
    const double reach = rj + ri + cut_extra;
    const double range = reach < contact ? contact : reach;  // std::max(reach, contact)
    const bool in = r2 < range * range;
    const double r = std::sqrt(r2);
    const double nx = dx / r, ny = dy / r, nz = dz / r;
    const double gap = r - ri - rj;
    const double overlap = contact - r;
    const bool touch = in & (overlap > 0);
    // Range terms: the adhesion table (AdhesionTable::force).
    double fn_range = 0.0;
    if constexpr (adhesion) {
      double u = (gap - s_min) * inv_ds;
      const bool beyond = u >= last;
      u = u < 0 ? 0.0 : u;
      u = beyond ? 0.0 : u;  // its value discarded below; the index stays in the table
      const int k = static_cast<int>(u);
      const double t = u - k;
      const double* const row = values + x.table_row[m];
      const double v0 = row[k], v1 = row[k + 1];
      const double table_force = v0 + t * (v1 - v0);
      // Beyond the table: AdhesionTable::force's 0. As a factor, not a select: a select after
      // the loads lets GCC move them into a branch, which keeps it from vectorising the loop.
      // The lane's value then is finite (index 0, t = 0), and 0.0 + (+-0) is +0 as 0.0 + 0.0.
      fn_range = 0.0 + table_force * (beyond ? 0.0 : 1.0);
    }
    // Contact terms (PairTerms::evaluate_contact), computed for every lane, kept where touching.
    const double reff = rci * rcj / (rci + rcj);
    double vrx = 0, vry = 0, vrz = 0, vn = 0, arm_i = 0, arm_j = 0;
    if constexpr (uses_velocity) {
      arm_i = rci - shift * overlap;
      arm_j = rcj - shift * overlap;
      const double cx = arm_i * x.wix[m] + arm_j * x.wjx[m],
                   cy = arm_i * x.wiy[m] + arm_j * x.wjy[m],
                   cz = arm_i * x.wiz[m] + arm_j * x.wjz[m];
      vrx = x.dvx[m] - (cy * nz - cz * ny);
      vry = x.dvy[m] - (cz * nx - cx * nz);
      vrz = x.dvz[m] - (cx * ny - cy * nx);
      vn = vrx * nx + vry * ny + vrz * nz;
    }
    double area = 0;
    if constexpr (uses_area) {  // contact_area (sliding_friction.hpp)
      const double cx = (rci * rci - rcj * rcj + r * r) / (2 * r);
      const double a2 = rci * rci - cx * cx;
      const double circle = M_PI * a2;
      area = a2 > 0 ? circle : 0.0;
    }
    double fn_contact = fn_range;
    if constexpr (hertz) {  // hertz_force_from_constant
      const double ov = touch ? overlap : 0.0;
      fn_contact = fn_contact + x.hertz_constant[m] * ov * std::sqrt(ov);
    }
    if constexpr (damping) {  // normal_damping_force
      const double d = 2 * reff;
      fn_contact = fn_contact + -damping_coefficient * d * d * vn;
    }
    double fbx = 0.0, fby = 0.0, fbz = 0.0;  // PairLoad::force before fn n
    double tix = 0.0, tiy = 0.0, tiz = 0.0, tjx = 0.0, tjy = 0.0, tjz = 0.0;
    double sx = x.slipx[m], sy = x.slipy[m], sz = x.slipz[m];
    if constexpr (sliding) {  // sliding_force and the SlidingFriction term's torques
      const double vtx = vrx - vn * nx, vty = vry - vn * ny, vtz = vrz - vn * nz;
      sx = sx + vtx * dt, sy = sy + vty * dt, sz = sz + vtz * dt;
      const double along = sx * nx + sy * ny + sz * nz;
      sx = sx - along * nx, sy = sy - along * ny, sz = sz - along * nz;
      const double f_max = shear_strength * area, k_t = f_max / slip_length;
      double ftx = -k_t * sx, fty = -k_t * sy, ftz = -k_t * sz;
      const double fnorm = std::sqrt(ftx * ftx + fty * fty + ftz * ftz);
      const bool slips = fnorm > f_max;
      const double scale = f_max / fnorm;
      const double scaled_x = ftx * scale, scaled_y = fty * scale, scaled_z = ftz * scale;
      ftx = slips ? scaled_x : ftx, fty = slips ? scaled_y : fty, ftz = slips ? scaled_z : ftz;
      sx = slips ? 0.0 : sx, sy = slips ? 0.0 : sy, sz = slips ? 0.0 : sz;
      fbx = 0.0 + ftx, fby = 0.0 + fty, fbz = 0.0 + ftz;
      const double lix = -arm_i * nx, liy = -arm_i * ny, liz = -arm_i * nz;
      const double ljx = -arm_j * nx, ljy = -arm_j * ny, ljz = -arm_j * nz;
      tix = 0.0 + (liy * ftz - liz * fty), tiy = 0.0 + (liz * ftx - lix * ftz),
      tiz = 0.0 + (lix * fty - liy * ftx);
      tjx = 0.0 + (ljy * ftz - ljz * fty), tjy = 0.0 + (ljz * ftx - ljx * ftz),
      tjz = 0.0 + (ljx * fty - ljy * ftx);
    }
    if constexpr (rolling) {  // rolling_torque
      const double wx = x.wix[m] - x.wjx[m], wy = x.wiy[m] - x.wjy[m], wz = x.wiz[m] - x.wjz[m];
      const double wn = wx * nx + wy * ny + wz * nz;
      const double wtx = wx - wn * nx, wty = wy - wn * ny, wtz = wz - wn * nz;
      const double scale = std::sqrt(wx * wx + wy * wy + wz * wz + w0 * w0);
      const double c = -(rolling_strength * area * reff / scale);
      const double mx = c * wtx, my = c * wty, mz = c * wtz;
      tix = tix + mx, tiy = tiy + my, tiz = tiz + mz;
      tjx = tjx - mx, tjy = tjy - my, tjz = tjz - mz;
    }
    // The pair's load: out of range none; within range the range terms' normal force along n;
    // touching the contact terms' too.
    const double fn = touch ? fn_contact : fn_range;
    fbx = touch ? fbx : 0.0, fby = touch ? fby : 0.0, fbz = touch ? fbz : 0.0;
    const double fx = fbx + fn * nx, fy = fby + fn * ny, fz = fbz + fn * nz;
    x.fx[m] = in ? fx : 0.0, x.fy[m] = in ? fy : 0.0, x.fz[m] = in ? fz : 0.0;
    x.tix[m] = touch ? tix : 0.0, x.tiy[m] = touch ? tiy : 0.0, x.tiz[m] = touch ? tiz : 0.0;
    x.tjx[m] = touch ? tjx : 0.0, x.tjy[m] = touch ? tjy : 0.0, x.tjz[m] = touch ? tjz : 0.0;
    // The slip kept: updated where touching, forgotten (open) elsewhere.
    x.slipx[m] = touch ? sx : 0.0, x.slipy[m] = touch ? sy : 0.0, x.slipz[m] = touch ? sz : 0.0;
    x.in_range[m] = in;
    x.touching[m] = touch;
    x.r[m] = r;
  }
}

}  // namespace filmdem::dem
