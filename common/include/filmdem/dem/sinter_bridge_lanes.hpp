#pragma once
// The sinter bridge law of sinter_bridge.hpp (our update: total normal force, tangential loads
// re-projected with their length kept), for a batch of bridges at once in structure-of-arrays
// form: each field one array over the batch's lanes, and the whole step one loop over the lanes
// without branches, which the compiler vectorises (`omp simd`; with the clones of cpu_clones.hpp,
// 4 or 8 bridges an instruction). Within a lane the operations and their order are those of
// sinter_bridge_step, bridge_may_break and the bridge loop's loads, with Eigen's left-to-right
// order of a dot product's and a squared length's terms: the same bits (a unit test compares the
// two on random bridges), since a vector lane's square root, division, product and sum round as
// the scalar ones do (no contraction: -ffp-contract=off; no errno branch: -fno-math-errno).
#include <cmath>
#include <cstddef>

#include "filmdem/bridge_history.hpp"
#include "filmdem/dem/sinter_bridge.hpp"

namespace filmdem::dem {

template <std::size_t Lanes>
struct SinterBridgeLanes {
  static constexpr std::size_t size = Lanes;
  // In: the geometry and motion of each lane's bridge.
  alignas(64) double dx[Lanes], dy[Lanes], dz[Lanes];     // x_i - x_j, minimum image, m
  alignas(64) double dvx[Lanes], dvy[Lanes], dvz[Lanes];  // v_i - v_j, m/s
  alignas(64) double wix[Lanes], wiy[Lanes], wiz[Lanes];  // spin of i, rad/s
  alignas(64) double wjx[Lanes], wjy[Lanes], wjz[Lanes];  // spin of j, rad/s
  alignas(64) double radius_i[Lanes], radius_j[Lanes];    // m
  alignas(64) double k_normal[Lanes], k_shear[Lanes], k_twist[Lanes], k_bend[Lanes];
  alignas(64) double rest_length[Lanes], bridge_radius[Lanes];  // m
  // In and out: the stored loads (normal force out only: it is total).
  alignas(64) double fnx[Lanes], fny[Lanes], fnz[Lanes];  // N
  alignas(64) double fsx[Lanes], fsy[Lanes], fsz[Lanes];  // N
  alignas(64) double mtx[Lanes], mty[Lanes], mtz[Lanes];  // N m
  alignas(64) double mbx[Lanes], mby[Lanes], mbz[Lanes];  // N m
  // Out: the loads on the primaries (force on i; j receives the opposite), the tension and
  // whether the break test's bound lets the bridge through (1 or 0).
  alignas(64) double fx[Lanes], fy[Lanes], fz[Lanes];
  alignas(64) double tix[Lanes], tiy[Lanes], tiz[Lanes];
  alignas(64) double tjx[Lanes], tjy[Lanes], tjz[Lanes];
  alignas(64) double tension[Lanes], may_break[Lanes];

  void load(std::size_t m, const SinterBridge& b, const BridgeStiffness& k) {
    k_normal[m] = k.normal;
    k_shear[m] = k.shear;
    k_twist[m] = k.twist;
    k_bend[m] = k.bend;
    rest_length[m] = b.rest_length;
    bridge_radius[m] = b.bridge_radius;
    fsx[m] = b.shear_force.x(), fsy[m] = b.shear_force.y(), fsz[m] = b.shear_force.z();
    mtx[m] = b.twist_moment.x(), mty[m] = b.twist_moment.y(), mtz[m] = b.twist_moment.z();
    mbx[m] = b.bend_moment.x(), mby[m] = b.bend_moment.y(), mbz[m] = b.bend_moment.z();
  }
  void set_motion(std::size_t m, const Eigen::Vector3d& d, const Eigen::Vector3d& dv,
                  const Eigen::Vector3d& wi, const Eigen::Vector3d& wj, double Ri, double Rj) {
    dx[m] = d.x(), dy[m] = d.y(), dz[m] = d.z();
    dvx[m] = dv.x(), dvy[m] = dv.y(), dvz[m] = dv.z();
    wix[m] = wi.x(), wiy[m] = wi.y(), wiz[m] = wi.z();
    wjx[m] = wj.x(), wjy[m] = wj.y(), wjz[m] = wj.z();
    radius_i[m] = Ri;
    radius_j[m] = Rj;
  }
  // A lane without a bridge (the batch's end, or a broken bridge): finite values whose results
  // nobody reads.
  void pad(std::size_t m) {
    SinterBridge none;
    none.rest_length = none.bridge_radius = 1e-9;
    load(m, none, BridgeStiffness{});
    const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
    set_motion(m, Eigen::Vector3d(1e-9, 0, 0), zero, zero, zero, 1e-9, 1e-9);
  }
  // The stored loads back into the bridge's state.
  void store(std::size_t m, SinterBridge& b) const {
    b.normal_force = {fnx[m], fny[m], fnz[m]};
    b.shear_force = {fsx[m], fsy[m], fsz[m]};
    b.twist_moment = {mtx[m], mty[m], mtz[m]};
    b.bend_moment = {mbx[m], mby[m], mbz[m]};
  }
  Eigen::Vector3d d(std::size_t m) const { return {dx[m], dy[m], dz[m]}; }
  Eigen::Vector3d force(std::size_t m) const { return {fx[m], fy[m], fz[m]}; }
  Eigen::Vector3d torque_i(std::size_t m) const { return {tix[m], tiy[m], tiz[m]}; }
  Eigen::Vector3d torque_j(std::size_t m) const { return {tjx[m], tjy[m], tjz[m]}; }
};

// keep_tangential (sinter_bridge.hpp) in one lane: unchanged where zero, else the projection
// onto the plane normal to n times len / now (where now > 0). A factor of 1 is exact, and
// single-level selects are what the compiler turns into vector blends.
[[gnu::always_inline]] inline void keep_tangential_lane(double& vx, double& vy, double& vz,
                                                        double nx, double ny, double nz) {
  const double len = std::sqrt(vx * vx + vy * vy + vz * vz);
  const double along = vx * nx + vy * ny + vz * nz;
  const double ux = vx - along * nx, uy = vy - along * ny, uz = vz - along * nz;
  const double now = std::sqrt(ux * ux + uy * uy + uz * uz);
  const bool keep = len == 0;
  const double ratio = len / now;
  const double s = !keep & (now > 0) ? ratio : 1.0;
  vx = (keep ? vx : ux) * s;
  vy = (keep ? vy : uy) * s;
  vz = (keep ? vz : uz) * s;
}

// One step of every lane: the bond axis and relative velocities as the bridge loop takes them
// (contact point dividing r by the radii; w_rel = (R_i w_i - R_j w_j) / r under the authors'
// rotation measure, w_i - w_j under Potyondy & Cundall's), sinter_bridge_reproject and
// sinter_bridge_increment, the tension, bridge_may_break and the loads on both primaries.
// The rotation measure and break mode are template arguments: a choice inside the loop would be a
// branch there, which keeps the compiler from vectorising it.
template <std::size_t Lanes, bool authors_rotation, BreakMode mode>
[[gnu::always_inline]] inline void sinter_bridge_lanes_step(const SinterBridgeParams& p,
                                                            SinterBridgeLanes<Lanes>& x,
                                                            double dt) {
  const double tensile = p.tensile_strength, shear_strength = p.shear_strength;
#pragma omp simd
  for (std::size_t m = 0; m < Lanes; ++m) {
    const double dx = x.dx[m], dy = x.dy[m], dz = x.dz[m];
    const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double nx = dx / r, ny = dy / r, nz = dz / r;
    const double Ri = x.radius_i[m], Rj = x.radius_j[m];
    const double li = r * Ri / (Ri + Rj), lj = r - li;
    const double wix = x.wix[m], wiy = x.wiy[m], wiz = x.wiz[m];
    const double wjx = x.wjx[m], wjy = x.wjy[m], wjz = x.wjz[m];
    // v_rel = (v_i - v_j) - (l_i w_i + l_j w_j) x n
    const double cx = li * wix + lj * wjx, cy = li * wiy + lj * wjy, cz = li * wiz + lj * wjz;
    const double vx = x.dvx[m] - (cy * nz - cz * ny), vy = x.dvy[m] - (cz * nx - cx * nz),
                 vz = x.dvz[m] - (cx * ny - cy * nx);
    const double vn = vx * nx + vy * ny + vz * nz;
    const double vtx = vx - vn * nx, vty = vy - vn * ny, vtz = vz - vn * nz;
    double wrx, wry, wrz;
    if constexpr (authors_rotation) {
      wrx = (Ri * wix - Rj * wjx) / r, wry = (Ri * wiy - Rj * wjy) / r,
      wrz = (Ri * wiz - Rj * wjz) / r;
    } else {
      wrx = wix - wjx, wry = wiy - wjy, wrz = wiz - wjz;
    }
    // sinter_bridge_reproject: the total normal force, and keep_tangential of the shear force
    // and the bending moment (unchanged where zero; not rescaled where the projection is zero).
    const double kn = x.k_normal[m], L0 = x.rest_length[m];
    const double fn_scale = kn * (L0 - r);
    const double fnx = fn_scale * nx, fny = fn_scale * ny, fnz = fn_scale * nz;
    double fsx = x.fsx[m], fsy = x.fsy[m], fsz = x.fsz[m];
    double mbx = x.mbx[m], mby = x.mby[m], mbz = x.mbz[m];
    keep_tangential_lane(fsx, fsy, fsz, nx, ny, nz);
    keep_tangential_lane(mbx, mby, mbz, nx, ny, nz);
    // sinter_bridge_increment (axial scale 1)
    const double ks_dt = x.k_shear[m] * dt;
    fsx -= ks_dt * vtx;
    fsy -= ks_dt * vty;
    fsz -= ks_dt * vtz;
    const double twist = x.mtx[m] * nx + x.mty[m] * ny + x.mtz[m] * nz;
    const double wn = 1.0 * (wrx * nx + wry * ny + wrz * nz);
    const double twist_now = twist - x.k_twist[m] * dt * wn;
    const double mtx = twist_now * nx, mty = twist_now * ny, mtz = twist_now * nz;
    const double kb_dt = x.k_bend[m] * dt;
    mbx -= kb_dt * (wrx - wn * nx);
    mby -= kb_dt * (wry - wn * ny);
    mbz -= kb_dt * (wrz - wn * nz);
    const double tension = kn * (r - L0);
    // bridge_may_break
    const double R = x.bridge_radius[m], inv = 1.0 / (M_PI * R * R * R);
    const double l1_normal = std::fabs(fnx) + std::fabs(fny) + std::fabs(fnz);
    (void)l1_normal;
    double N = tension;
    if constexpr (mode == BreakMode::magnitude) N = l1_normal;
    if constexpr (mode == BreakMode::tension) N = 0.0 < tension ? tension : 0.0;  // std::max
    const double n_part = N * (R * inv);
    const double bend_part = (std::fabs(mbx) + std::fabs(mby) + std::fabs(mbz)) * (4 * inv);
    const double shear_part = (std::fabs(fsx) + std::fabs(fsy) + std::fabs(fsz)) * (R * inv);
    const double twist_part = (std::fabs(mtx) + std::fabs(mty) + std::fabs(mtz)) * (2 * inv);
    constexpr double margin = 1e-9;
    const double sigma = n_part + bend_part + margin * (std::fabs(n_part) + bend_part);
    const double tau = (shear_part + twist_part) * (1 + margin);
    x.may_break[m] = static_cast<double>((sigma >= tensile) | (tau >= shear_strength));
    // The loads: force on i, the moments with the shear force's lever arms from each centre.
    x.fx[m] = fnx + fsx, x.fy[m] = fny + fsy, x.fz[m] = fnz + fsz;
    const double Mx = mtx + mbx, My = mty + mby, Mz = mtz + mbz;
    const double aix = -li * nx, aiy = -li * ny, aiz = -li * nz;  // (-l_i n) x F_s
    x.tix[m] = Mx + (aiy * fsz - aiz * fsy);
    x.tiy[m] = My + (aiz * fsx - aix * fsz);
    x.tiz[m] = Mz + (aix * fsy - aiy * fsx);
    const double ajx = lj * nx, ajy = lj * ny, ajz = lj * nz;  // -M - (l_j n) x F_s
    x.tjx[m] = -Mx - (ajy * fsz - ajz * fsy);
    x.tjy[m] = -My - (ajz * fsx - ajx * fsz);
    x.tjz[m] = -Mz - (ajx * fsy - ajy * fsx);
    x.fnx[m] = fnx, x.fny[m] = fny, x.fnz[m] = fnz;
    x.fsx[m] = fsx, x.fsy[m] = fsy, x.fsz[m] = fsz;
    x.mtx[m] = mtx, x.mty[m] = mty, x.mtz[m] = mtz;
    x.mbx[m] = mbx, x.mby[m] = mby, x.mbz[m] = mbz;
    x.tension[m] = tension;
  }
}

// sinter_bridge_lanes_step for the scene's rotation measure and break mode.
template <std::size_t Lanes>
[[gnu::always_inline]] inline void sinter_bridge_lanes_step(const SinterBridgeParams& p,
                                                            SinterBridgeLanes<Lanes>& x,
                                                            double dt) {
  const bool authors = p.rotation == BridgeRotation::authors;
  switch (p.break_mode) {
    case BreakMode::magnitude:
      return authors ? sinter_bridge_lanes_step<Lanes, true, BreakMode::magnitude>(p, x, dt)
                     : sinter_bridge_lanes_step<Lanes, false, BreakMode::magnitude>(p, x, dt);
    case BreakMode::tension:
      return authors ? sinter_bridge_lanes_step<Lanes, true, BreakMode::tension>(p, x, dt)
                     : sinter_bridge_lanes_step<Lanes, false, BreakMode::tension>(p, x, dt);
    case BreakMode::signed_tension:
      return authors ? sinter_bridge_lanes_step<Lanes, true, BreakMode::signed_tension>(p, x, dt)
                     : sinter_bridge_lanes_step<Lanes, false, BreakMode::signed_tension>(p, x, dt);
  }
}

}  // namespace filmdem::dem
