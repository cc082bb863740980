#include "filmdem/porosity.hpp"

#include <algorithm>
#include <cmath>

#include "filmdem/error.hpp"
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

Region bulk_region(const SolidProfile& p, double tol, int smooth) {
  const int nb = static_cast<int>(p.solid_fraction.size());
  if (smooth < 1) throw UsageError("--smooth must be >= 1");
  if (!(tol > 0)) throw UsageError("--flat-tolerance must be > 0");
  std::vector<double> s(nb, 0.0);
  for (int b = 0; b < nb; ++b) {
    const int lo = std::max(0, b - smooth / 2), hi = std::min(nb - 1, b + smooth / 2);
    for (int k = lo; k <= hi; ++k) s[b] += p.solid_fraction[k];
    s[b] /= (hi - lo + 1);
  }
  std::vector<double> middle(s.begin() + nb / 4, s.begin() + std::max(nb / 4 + 1, 3 * nb / 4));
  std::nth_element(middle.begin(), middle.begin() + middle.size() / 2, middle.end());
  const double plateau = middle[middle.size() / 2];
  // Outside in: the bulk starts at the first bin from the substrate, and ends at the first bin
  // from the top, where the smoothed profile reaches (1 - tol) of the plateau. Fluctuations inside
  // the bulk do not cut it short.
  const double threshold = (1 - tol) * plateau;
  int lo = 0, hi = nb - 1;
  while (lo < nb && s[lo] < threshold) ++lo;
  while (hi >= 0 && s[hi] < threshold) --hi;
  if (!(plateau > 0) || hi - lo + 1 < 3)
    throw DataError(
        "the bulk region (flat solid-fraction profile) is thinner than three bins; "
        "give --zmin/--zmax or a smaller --bin-width");
  const double w = p.bin_width, z0 = p.z.front() - 0.5 * w;
  return {z0 + lo * w, z0 + (hi + 1) * w};
}

Region wall_region(const Film& f, const std::string& where) {
  auto lo = f.observables.find("wall_lower_position"),
       hi = f.observables.find("wall_upper_position");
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
  cli.at_least("smooth", 1);
  cli.within("flat-tolerance", 0, 1, true, true);
  po::options_description& d = cli.options();
  po::options_description r("Region");
  r.add_options()("region", po::value(&region)->default_value(region),
                  "bulk, walls (between the walls) or all")(
      "zmin", po::value(&zmin), "lower end of the region (m); with --zmax overrides --region")(
      "zmax", po::value(&zmax), "upper end of the region (m)")(
      "bin-width", po::value(&bin_width)->default_value(bin_width),
      "bin width of the solid-fraction profile (m)")("smooth",
                                                     po::value(&smooth)->default_value(smooth),
                                                     "running-mean width of the profile (bins)")(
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
    reg = bulk_region(profile, tolerance, smooth);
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
