#pragma once
// The input of a distributed run of free primaries is read on rank 0 alone (stage_command.cpp).
// The other ranks get the film without its primaries (film_shell: box, frame, observables,
// provenance, the small extras), the whole film's facts that the engine's setup needs
// (FilmFacts), and the rows of the primaries they hold at the start, with their bridges and
// history rows (FilmShare). No rank but 0 holds the whole film, at any time.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "column_domain.hpp"
#include "filmdem/dem/adhesion_table.hpp"
#include "filmdem/dem/communicator.hpp"
#include "filmdem/dem/scene.hpp"
#include "filmdem/film.hpp"

namespace filmdem::dem {

// Whether an extra of a film of `primaries` holds rows of primaries or of their contacts (the
// engine's per-primary arrays, the contact and wall history): those go in the shares, the rest
// in the shell.
bool is_row_extra(const std::string& name, const Film::Extra& x, std::size_t primaries);

// The film without its per-primary data, bridges and row extras.
Film film_shell(const Film& film);

struct FilmFacts {
  std::uint64_t size = 0, bridges = 0;
  double largest_radius = 0;          // nominal, m
  double largest_contact_radius = 0;  // m
  double longest_bridge = 0;          // the longest rest length of the film's bridges, m
  double lowest = 0, highest = 0;     // the contact spheres' lowest bottom and highest top, m
  AdhesionTable::Classes classes;     // the adhesion table's classes of the film's diameters
};

// From a film held whole. Throws DataError for a film without particles or a diameter outside
// the model's range.
FilmFacts film_facts(const Film& film, const Scene& scene);
// Rank 0 computes them from the film it read and every rank returns them. Collective.
FilmFacts share_facts(const Film& film, const Scene& scene, const Communicator& comm);

struct FilmShare {
  InitialRows held;
  // Per held row, in film order: position, velocity, angular velocity, radius, aggregate; the
  // bridges whose first primary is held (film indices); the frame's step and engine_state; the
  // row extras cut to the held rows (contact history: pairs of two held primaries).
  Film rows;
  std::vector<std::uint32_t> bridge_id;  // each bridge's index in the film
};

// Rank 0 cuts the film it read into the ranks' shares by held_of() (every rank's held rows) and
// sends each rank its own, one at a time; every rank returns its share. Collective.
FilmShare scatter_shares(const Film& film, const std::function<std::vector<InitialRows>()>& held_of,
                         const Communicator& comm);

}  // namespace filmdem::dem
