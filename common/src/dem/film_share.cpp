#include "film_share.hpp"

#include <algorithm>

#include "filmdem/error.hpp"
#include "filmdem/film_keys.hpp"
#include "filmdem/units.hpp"
#include "rank_message.hpp"

namespace filmdem::dem {

namespace {

bool is_primary_rows(const std::string& name, const Film::Extra& x, std::size_t primaries) {
  // The engine's per-primary arrays (engine_force, engine_torque, engine_position_at_build, the
  // rigid variant's engine_body_offset): [N][3].
  return name.rfind("engine_", 0) == 0 && x.dims.size() == 2 && x.dims[1] == 3 &&
         x.dims[0] == static_cast<std::int64_t>(primaries);
}

bool held_row(const std::vector<std::uint32_t>& held, std::uint64_t film_index) {
  return std::binary_search(held.begin(), held.end(), film_index);
}

void put_string(Packer& pk, const std::string& s) {
  pk.put_vector(std::vector<char>(s.begin(), s.end()));
}

std::string get_string(Unpacker& up) {
  const auto v = up.get_vector<char>();
  return std::string(v.begin(), v.end());
}

// A rank's share of the film: the rows it holds (`held`), their bridges and history rows.
std::vector<char> pack_share(const Film& film, const InitialRows& held) {
  const auto& rows = held.film_index;
  std::vector<char> out;
  Packer pk{out};
  pk.put_vector(rows);
  pk.put_vector(held.owned);
  pk.put(static_cast<std::int64_t>(film.step));
  pk.put(film.time);
  auto cut = [&](const auto& v) {
    std::decay_t<decltype(v)> part;
    if (!v.empty()) {
      part.reserve(rows.size());
      for (std::uint32_t g : rows) part.push_back(v[g]);
    }
    pk.put_vector(part);
  };
  cut(film.position);
  cut(film.velocity);
  cut(film.angular_velocity);
  cut(film.radius);
  cut(film.aggregate);
  std::vector<SinterBridge> bridges;
  std::vector<std::uint32_t> ids;
  for (std::size_t b = 0; b < film.bridges.size(); ++b)
    if (held_row(rows, static_cast<std::uint64_t>(film.bridges[b].i))) {
      bridges.push_back(film.bridges[b]);
      ids.push_back(static_cast<std::uint32_t>(b));
    }
  pk.put_vector(bridges);
  pk.put_vector(ids);
  std::vector<std::pair<std::string, Film::Extra>> extras;
  for (const auto& [name, x] : film.extras) {
    Film::Extra part{x.dims, {}, x.unit};
    if (name == key::engine_state) {
      part.values = x.values;
    } else if (is_primary_rows(name, x, film.size())) {
      part.dims[0] = static_cast<std::int64_t>(rows.size());
      part.values.reserve(3 * rows.size());
      for (std::uint32_t g : rows)
        part.values.insert(part.values.end(), x.values.begin() + 3 * g,
                           x.values.begin() + 3 * g + 3);
    } else if ((name == key::contact_history || name == key::engine_wall_history) &&
               x.dims.size() == 2 && x.dims[1] >= 2) {
      // Contact rows (i, j, ...) of two held primaries (apply_contact_rows needs both); wall
      // rows (i, ...) of a held one.
      const auto cols = static_cast<std::size_t>(x.dims[1]);
      const bool pair = name == key::contact_history;
      for (std::size_t r = 0; r + cols <= x.values.size(); r += cols)
        if (held_row(rows, static_cast<std::uint64_t>(x.values[r])) &&
            (!pair || held_row(rows, static_cast<std::uint64_t>(x.values[r + 1]))))
          part.values.insert(part.values.end(), x.values.begin() + r, x.values.begin() + r + cols);
      part.dims[0] = static_cast<std::int64_t>(part.values.size() / cols);
    } else {
      continue;  // in the shell
    }
    extras.emplace_back(name, std::move(part));
  }
  pk.put(static_cast<std::uint64_t>(extras.size()));
  for (const auto& [name, x] : extras) {
    put_string(pk, name);
    put_string(pk, x.unit);
    pk.put_vector(x.dims);
    pk.put_vector(x.values);
  }
  return out;
}

FilmShare unpack_share(const std::vector<char>& in) {
  FilmShare s;
  Unpacker up{in};
  s.held.film_index = up.get_vector<std::uint32_t>();
  s.held.owned = up.get_vector<std::uint8_t>();
  s.rows.step = up.get<std::int64_t>();
  s.rows.time = up.get<double>();
  s.rows.position = up.get_vector<Vec3>();
  s.rows.velocity = up.get_vector<Vec3>();
  s.rows.angular_velocity = up.get_vector<Vec3>();
  s.rows.radius = up.get_vector<double>();
  s.rows.aggregate = up.get_vector<std::int64_t>();
  s.rows.bridges = up.get_vector<SinterBridge>();
  s.bridge_id = up.get_vector<std::uint32_t>();
  const auto extras = up.get<std::uint64_t>();
  for (std::uint64_t k = 0; k < extras; ++k) {
    const std::string name = get_string(up);
    Film::Extra x;
    x.unit = get_string(up);
    x.dims = up.get_vector<std::int64_t>();
    x.values = up.get_vector<double>();
    s.rows.extras[name] = std::move(x);
  }
  if (!up.done()) throw DataError("internal error: a film share longer than its contents");
  return s;
}

}  // namespace

bool is_row_extra(const std::string& name, const Film::Extra& x, std::size_t primaries) {
  return name == key::contact_history || name == key::engine_wall_history ||
         is_primary_rows(name, x, primaries);
}

Film film_shell(const Film& film) {
  Film s;
  s.box = film.box;
  s.step = film.step;
  s.time = film.time;
  s.observables = film.observables;
  s.provenance = film.provenance;
  for (const auto& [name, x] : film.extras)
    if (!is_row_extra(name, x, film.size())) s.extras[name] = x;
  return s;
}

FilmFacts film_facts(const Film& film, const Scene& scene) {
  if (film.size() == 0) throw DataError("the film has no particles");
  FilmFacts f;
  f.size = film.size();
  f.bridges = film.bridges.size();
  f.lowest = 1e300;
  f.highest = -1e300;
  std::vector<double> diameters(film.size());
  for (std::size_t g = 0; g < film.size(); ++g) {
    const double d = 2 * film.radius[g];
    if (scene.sizes.core_diameter(d) <= 0)
      throw DataError("particle " + std::to_string(g) + ": diameter " + length_text(d) +
                      " is below the core offset " + length_text(scene.sizes.core_offset) +
                      " (the model is valid for TiO2 primaries of 5-20 nm)");
    diameters[g] = d;
    const double rc = 0.5 * scene.sizes.contact_diameter(d);
    f.largest_radius = std::max(f.largest_radius, film.radius[g]);
    f.largest_contact_radius = std::max(f.largest_contact_radius, rc);
    f.lowest = std::min(f.lowest, film.position[g].z() - rc);
    f.highest = std::max(f.highest, film.position[g].z() + rc);
  }
  for (const auto& b : film.bridges) f.longest_bridge = std::max(f.longest_bridge, b.rest_length);
  f.classes = AdhesionTable::classes_of(scene.table, diameters);
  return f;
}

FilmFacts share_facts(const Film& film, const Scene& scene, const Communicator& comm) {
  std::vector<char> bytes;
  if (comm.root()) {
    const FilmFacts f = film_facts(film, scene);
    Packer pk{bytes};
    pk.put(f.size);
    pk.put(f.bridges);
    for (double x : {f.largest_radius, f.largest_contact_radius, f.longest_bridge, f.lowest,
                     f.highest, f.classes.d_min, f.classes.d_max})
      pk.put(x);
    pk.put_vector(f.classes.distinct);
    pk.put_vector(f.classes.diameter);
  }
  comm.broadcast(bytes);
  FilmFacts f;
  Unpacker up{bytes};
  f.size = up.get<std::uint64_t>();
  f.bridges = up.get<std::uint64_t>();
  for (double* x : {&f.largest_radius, &f.largest_contact_radius, &f.longest_bridge, &f.lowest,
                    &f.highest, &f.classes.d_min, &f.classes.d_max})
    *x = up.get<double>();
  f.classes.distinct = up.get_vector<double>();
  f.classes.diameter = up.get_vector<double>();
  return f;
}

FilmShare scatter_shares(const Film& film, const std::function<std::vector<InitialRows>()>& held_of,
                         const Communicator& comm) {
  std::vector<InitialRows> held;
  if (comm.root()) held = held_of();
  return unpack_share(comm.scatter([&](int r) {
    std::vector<char> bytes = pack_share(film, held[static_cast<std::size_t>(r)]);
    held[static_cast<std::size_t>(r)] = {};  // sent: its rows are no longer needed here
    return bytes;
  }));
}

}  // namespace filmdem::dem
