// What a contact and a bridge carry in film indices (files, migration, the gather on rank 0).
#include "filmdem/dem/engine.hpp"

namespace filmdem::dem {

void Engine::add_contact_row(std::vector<double>& rows, std::size_t i, std::size_t j,
                             std::uint32_t slot) const {
  if (list_.has_history(slot)) list_.append_row(rows, film_index(i), film_index(j), slot);
}

std::vector<double> Engine::contact_rows() const {
  std::vector<double> rows;
  for (std::size_t i = 0; i < n_; ++i)
    if (particles_.owned[i])
      for (std::uint32_t k = list_.start[i]; k < list_.start[i + 1]; ++k)
        add_contact_row(rows, i, list_.partner[k], list_.slot[k]);
  return rows;
}

SinterBridge Engine::bridge_in_film_indices(std::size_t b) const {
  SinterBridge x = bridges_[b];
  x.i = static_cast<std::int64_t>(film_index(static_cast<std::size_t>(x.i)));
  x.j = static_cast<std::int64_t>(film_index(static_cast<std::size_t>(x.j)));
  return x;
}

void Engine::set_bridge_from_film_indices(std::size_t film_bridge, SinterBridge x) {
  x.i = static_cast<std::int64_t>(engine_index(static_cast<std::size_t>(x.i)));
  x.j = static_cast<std::int64_t>(engine_index(static_cast<std::size_t>(x.j)));
  bridges_[bridge_engine_index(film_bridge)] = x;
}

}  // namespace filmdem::dem
