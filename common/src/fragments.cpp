#include "filmdem/fragments.hpp"

#include <algorithm>
#include <numeric>

#include "filmdem/error.hpp"

namespace filmdem {

std::vector<std::int64_t> bridge_components(std::size_t n, const std::vector<SinterBridge>& bridges,
                                            bool intact_only, std::size_t& count) {
  std::vector<std::size_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](std::size_t a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  for (const auto& b : bridges) {
    if (intact_only && b.status != BridgeStatus::intact) continue;
    const std::size_t a = find(static_cast<std::size_t>(b.i)),
                      c = find(static_cast<std::size_t>(b.j));
    if (a != c) parent[std::max(a, c)] = std::min(a, c);
  }
  std::vector<std::int64_t> label(n, -1), root_label(n, -1);
  count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t r = find(i);
    if (root_label[r] < 0) root_label[r] = static_cast<std::int64_t>(count++);
    label[i] = root_label[r];
  }
  return label;
}

double median_size(std::vector<std::int64_t> s) {
  if (s.empty()) return 0;
  std::sort(s.begin(), s.end());
  return static_cast<double>(s[(s.size() - 1) / 2]);
}

namespace {
std::vector<std::int64_t> sizes_of(const std::vector<std::int64_t>& label, std::size_t count) {
  std::vector<std::int64_t> sizes(count, 0);
  for (std::int64_t l : label) ++sizes[static_cast<std::size_t>(l)];
  return sizes;
}
double singles(const std::vector<std::int64_t>& sizes) {
  if (sizes.empty()) return 0;
  return static_cast<double>(std::count(sizes.begin(), sizes.end(), 1)) /
         static_cast<double>(sizes.size());
}
}  // namespace

FragmentStats fragment_statistics(const Film& f, const std::string& where) {
  if (f.bridges.empty())
    throw DataError(where +
                    ": /connectivity/sinter_bridges: the film has no sinter bridges (they "
                    "are created by dem-run; run a dem-run stage first)");
  FragmentStats s;
  std::size_t nb = 0, na = 0;
  const auto before = bridge_components(f.size(), f.bridges, false, nb);
  const auto after = bridge_components(f.size(), f.bridges, true, na);
  s.sizes_before = sizes_of(before, nb);
  s.sizes_after = sizes_of(after, na);
  s.median_before = median_size(s.sizes_before);
  s.median_after = median_size(s.sizes_after);
  s.single_fraction_before = singles(s.sizes_before);
  s.single_fraction_after = singles(s.sizes_after);
  s.single_primary_fraction =
      static_cast<double>(std::count(s.sizes_after.begin(), s.sizes_after.end(), 1)) /
      static_cast<double>(f.size());
  s.bridges_initial = static_cast<long>(f.bridges.size());
  for (const auto& b : f.bridges) {
    if (b.status == BridgeStatus::broken_normal) ++s.broken_normal;
    if (b.status == BridgeStatus::broken_tangential) ++s.broken_tangential;
    if (b.status != BridgeStatus::intact) s.broken_z.push_back(b.break_position.z());
  }
  return s;
}

}  // namespace filmdem
