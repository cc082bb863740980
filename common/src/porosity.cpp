#include "filmdem/porosity.hpp"

#include <algorithm>
#include <boost/program_options.hpp>
#include <cmath>

#include "filmdem/error.hpp"
#include "filmdem/film_keys.hpp"
#include "filmdem/progress.hpp"
#include "filmdem/rng.hpp"
#include "filmdem/units.hpp"

namespace filmdem {

SolidProfile solid_fraction_profile(const Film& f, double w) {
  if (!(w > 0)) throw UsageError("--bin-width must be > 0");
  double z0 = 1e300, z1 = -1e300;
  for (std::size_t i = 0; i < f.size(); ++i) {
    z0 = std::min(z0, f.position[i].z() - f.radius[i]);
    z1 = std::max(z1, f.position[i].z() + f.radius[i]);
  }
  const int nb = std::max(1, static_cast<int>(std::ceil((z1 - z0) / w)));
  SolidProfile p;
  p.bin_width = w;
  p.solid_fraction.assign(nb, 0.0);
  for (int b = 0; b < nb; ++b) p.z.push_back(z0 + (b + 0.5) * w);
  // Volume of a sphere of radius r between heights t0 and t1 from its centre:
  // pi [r^2 t - t^3 / 3] evaluated between the limits clipped to [-r, r].
  auto segment = [](double r, double t0, double t1) {
    t0 = std::max(t0, -r);
    t1 = std::min(t1, r);
    if (t1 <= t0) return 0.0;
    return M_PI * (r * r * (t1 - t0) - (t1 * t1 * t1 - t0 * t0 * t0) / 3);
  };
  for (std::size_t i = 0; i < f.size(); ++i) {
    const double zc = f.position[i].z(), r = f.radius[i];
    const int b0 = std::max(0, static_cast<int>((zc - r - z0) / w));
    const int b1 = std::min(nb - 1, static_cast<int>((zc + r - z0) / w));
    for (int b = b0; b <= b1; ++b)
      p.solid_fraction[b] += segment(r, z0 + b * w - zc, z0 + (b + 1) * w - zc);
  }
  const double slab = f.box.edges.x() * f.box.edges.y() * w;
  for (double& v : p.solid_fraction) v /= slab;
  return p;
}

Region bulk_region(const SolidProfile& p, double tol, double smooth_length) {
  const int nb = static_cast<int>(p.solid_fraction.size());
  const double w = p.bin_width, z0 = p.z.front() - 0.5 * w;
  if (!(smooth_length > 0)) throw UsageError("--smooth-length must be > 0");
  if (!(tol > 0 && tol < 1)) throw UsageError("--flat-tolerance must lie in (0, 1)");
  // Running mean over the smoothing length (odd number of bins): it averages out the layering of
  // primaries, so "flat" means flat on the scale of a few primaries, whatever the bin width.
  const int half = std::max(0, static_cast<int>(std::lround(0.5 * smooth_length / w)));
  std::vector<double> sum(nb + 1, 0.0), s(nb, 0.0);
  for (int b = 0; b < nb; ++b) sum[b + 1] = sum[b] + p.solid_fraction[b];
  for (int b = 0; b < nb; ++b) {
    const int lo = std::max(0, b - half), hi = std::min(nb - 1, b + half);
    s[b] = (sum[hi + 1] - sum[lo]) / (hi - lo + 1);
  }
  // The plateau: the median of the smoothed profile over the middle half of the film's solid
  // (between the 25% and 75% points of its cumulative volume), which a sparse top or the
  // substrate layer cannot move.
  const double total = sum[nb];
  if (!(total > 0)) throw DataError("the film has no solid: no bulk region");
  int q1 = 0, q3 = nb - 1;
  while (q1 < nb - 1 && sum[q1 + 1] < 0.25 * total) ++q1;
  while (q3 > q1 && sum[q3] > 0.75 * total) --q3;
  std::vector<double> middle(s.begin() + q1, s.begin() + q3 + 1);
  std::nth_element(middle.begin(), middle.begin() + middle.size() / 2, middle.end());
  const double plateau = middle[middle.size() / 2];
  // Outside in: the bulk starts at the first bin from the substrate, and ends at the first bin
  // from the top, where the smoothed profile reaches (1 - tol) of the plateau (fluctuations
  // inside do not cut it short); both ends then move in by half the window, which still saw the
  // outside there.
  const double threshold = (1 - tol) * plateau;
  int lo = 0, hi = nb - 1;
  while (lo < nb && s[lo] < threshold) ++lo;
  while (hi >= 0 && s[hi] < threshold) --hi;
  lo += half;
  hi -= half;
  const double thick = (hi - lo + 1) * w, least = 2 * smooth_length;
  if (!(plateau > 0) || thick < least)
    throw DataError("the film has no bulk region: its flat part (solid fraction within " +
                    std::to_string(static_cast<int>(std::lround(100 * tol))) +
                    "% of the plateau) is " + length_text(std::max(0.0, thick)) +
                    " thick, less than twice the smoothing length (" + length_text(least) +
                    "); analyse --region all, give --zmin/--zmax, or use a thicker film");
  return {z0 + lo * w, z0 + (hi + 1) * w};
}

Region wall_region(const Film& f, const std::string& where) {
  auto lo = f.observables.find(key::wall_lower_position),
       hi = f.observables.find(key::wall_upper_position);
  if (lo == f.observables.end() || hi == f.observables.end() || lo->second.value.empty() ||
      hi->second.value.empty())
    throw DataError(where +
                    ": /observables/wall_lower_position, wall_upper_position: missing "
                    "(--region walls needs a film written by dem-run)");
  return {lo->second.value.back(), hi->second.value.back()};
}

namespace po = boost::program_options;

void RegionOptions::add_to(Cli& cli) {
  // A profile of more than about a million bins is a typing error, not a finer analysis.
  cli.within("bin-width", 1e-10, 1e-3);
  cli.within("smooth-length", 1e-10, 1e-3);
  cli.within("flat-tolerance", 0, 1, true, true);
  po::options_description& d = cli.options();
  po::options_description r("Region");
  r.add_options()("region", po::value(&region)->default_value(region),
                  "bulk, walls (between the walls) or all")(
      "zmin", po::value(&zmin), "lower end of the region (m); with --zmax overrides --region")(
      "zmax", po::value(&zmax), "upper end of the region (m)")(
      "bin-width", po::value(&bin_width)->default_value(bin_width),
      "bin width of the solid-fraction profile (m)")(
      "smooth-length", po::value(&smooth_length)->default_value(smooth_length),
      "running-mean width of the profile for the bulk rule (m)")(
      "flat-tolerance", po::value(&tolerance)->default_value(tolerance),
      "relative deviation still counted as flat");
  d.add(r);
}

void RegionOptions::resolve(const po::variables_map& vm) {
  if (vm.count("zmin") != vm.count("zmax")) throw UsageError("give both --zmin and --zmax");
  manual = vm.count("zmin") > 0;
  if (manual) {
    if (!(zmax > zmin)) throw UsageError("the region is empty: --zmax must exceed --zmin");
    region = "manual";
  } else if (region != "bulk" && region != "walls" && region != "all") {
    throw UsageError("--region must be bulk, walls or all");
  }
}

Region RegionOptions::select(const Film& film, const SphereGrid& grid, const SolidProfile& profile,
                             const std::string& where) const {
  Region reg;
  if (manual)
    reg = {zmin, zmax};
  else if (grid.periodic_z())  // a periodic packing is bulk everywhere: the whole box
    reg = {grid.z_min(), grid.z_max()};
  else if (region == "bulk")
    reg = bulk_region(profile, tolerance, smooth_length);
  else if (region == "walls")
    reg = wall_region(film, where);
  else
    reg = {grid.z_min(), grid.z_max()};
  if (reg.zmax <= grid.z_min() || reg.zmin >= grid.z_max())
    throw DataError(where + ": the region [" + length_text(reg.zmin) + ", " +
                    length_text(reg.zmax) + "] lies outside the film [" +
                    length_text(grid.z_min()) + ", " + length_text(grid.z_max()) + "]");
  return reg;
}

PorosityEstimate monte_carlo_porosity(const SphereGrid& grid, const Region& region, long samples,
                                      double target_error, long max_samples, std::uint64_t seed,
                                      bool quiet) {
  if (!(region.zmax > region.zmin)) throw DataError("the analysed region is empty (zmax <= zmin)");
  const Box& box = grid.box();
  const long batch = 1l << 18;
  long n = 0, solid = 0;
  PorosityEstimate est;
  ProgressBar bar("porosity", target_error > 0 ? 0 : static_cast<std::uint64_t>(samples), quiet);
  for (;;) {
    const long count = target_error > 0 ? batch : samples;
    long hits = 0;
    // In chunks, so that the progress bar moves; integer counts make the sum order-free.
    for (long c0 = n; c0 < n + count; c0 += batch) {
      const long c1 = std::min(n + count, c0 + batch);
#pragma omp parallel for reduction(+ : hits) schedule(static)
      for (long k = c0; k < c1; ++k) {
        CounterRng rng(seed, 30, static_cast<std::uint64_t>(k));
        const Vec3 p(box.offset.x() + rng.uniform() * box.edges.x(),
                     box.offset.y() + rng.uniform() * box.edges.y(),
                     region.zmin + rng.uniform() * (region.zmax - region.zmin));
        hits += grid.inside(p) ? 1 : 0;
      }
      bar.update(static_cast<std::uint64_t>(c1));
    }
    n += count;
    solid += hits;
    est.samples = n;
    est.porosity = 1.0 - static_cast<double>(solid) / static_cast<double>(n);
    est.standard_error = std::sqrt(est.porosity * (1 - est.porosity) / static_cast<double>(n));
    if (target_error <= 0 || est.standard_error <= target_error || n >= max_samples) break;
    // A film with no solid (or no pore) gives a zero error at once; that stops too.
  }
  return est;
}

}  // namespace filmdem
