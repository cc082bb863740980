#pragma once
// The registry of pair terms (pair_term.hpp says what a term is). The pair loop composes the
// scene's terms in the order listed here, which is the order their contributions are added and so
// part of every result's bits; an effect's bit is its row's position (capillary = bit 0, ...).
// A contact slot holds the history of every term that has one, in list order (history_offset).
// Adding a term, with or without history: its header, one entry in PairTerms, its tests, its docs.
#include <cstddef>
#include <iterator>
#include <tuple>
#include <type_traits>
#include <utility>

#include "filmdem/dem/adhesion_table.hpp"
#include "filmdem/dem/effects.hpp"
#include "filmdem/dem/hertz_repulsion.hpp"
#include "filmdem/dem/normal_damping.hpp"
#include "filmdem/dem/pair_term.hpp"
#include "filmdem/dem/rolling_resistance.hpp"
#include "filmdem/dem/sliding_friction.hpp"

namespace filmdem::dem {

// How many values term T keeps per contact (its `history` row; none without one).
template <class T, class = void>
struct history_size_of : std::integral_constant<std::size_t, 0> {};
template <class T>
struct history_size_of<T, std::void_t<decltype(T::history)>>
    : std::integral_constant<std::size_t, std::size(T::history)> {};

// The velocities a pair's terms may read (read only inside the terms that use them).
struct PairBodies {
  const Eigen::Vector3d &vi, &vj, &wi, &wj;
};

template <class... Terms>
struct PairTermList {
  // Every term's parameters, in list order (Scene::params<T>() picks one).
  using Params = std::tuple<typename Terms::Params...>;
  static constexpr std::size_t size = sizeof...(Terms);
  static constexpr std::size_t rows[] = {std::size(Terms::effects)...};
  static constexpr std::size_t effect_count = (std::size(Terms::effects) + ...);
  static_assert(effect_count <= 16, "pair effects use bits 0-15 (effects.hpp)");
  static constexpr unsigned all_bits = (1u << effect_count) - 1;
  // Values per contact slot: every term's history, in list order.
  static constexpr std::size_t history_size = (history_size_of<Terms>::value + ... + 0);
  static_assert(((history_size_of<Terms>::value == 0 || Terms::reach == PairReach::contact) && ...),
                "history is kept per contact: only contact terms have it");

  template <class T>
  static constexpr std::size_t index_of() {
    constexpr bool same[] = {std::is_same_v<T, Terms>...};
    for (std::size_t k = 0; k < size; ++k)
      if (same[k]) return k;
    return size;
  }
  // The effect bits that switch term T on.
  template <class T>
  static constexpr unsigned bits() {
    constexpr std::size_t t = index_of<T>();
    static_assert(t < size, "not a term of this list");
    std::size_t offset = 0;
    for (std::size_t k = 0; k < t; ++k) offset += rows[k];
    return ((1u << rows[t]) - 1) << offset;
  }

  // Where term T's history starts in a slot.
  template <class T>
  static constexpr std::size_t history_offset() {
    constexpr std::size_t t = index_of<T>();
    static_assert(t < size, "not a term of this list");
    constexpr std::size_t sizes[] = {history_size_of<Terms>::value..., 0};
    std::size_t offset = 0;
    for (std::size_t k = 0; k < t; ++k) offset += sizes[k];
    return offset;
  }
  // f(value) for every value of a slot, in slot order (the contact-history rows' columns).
  template <class F>
  static void for_each_history_value(F&& f) {
    auto values_of = [&](auto term) {
      if constexpr (history_size_of<decltype(term)>::value > 0)
        for (const HistoryValue& v : decltype(term)::history) f(v);
    };
    (values_of(Terms{}), ...);
  }

  // f(row, bit) for every effect row in list order.
  template <class F>
  static void for_each_effect(F&& f) {
    unsigned bit = 1;
    auto rows_of = [&](const auto& effects) {
      for (const EffectRow& row : effects) {
        f(row, bit);
        bit <<= 1;
      }
    };
    (rows_of(Terms::effects), ...);
  }
  // f(term, params) for every term; term is a value of the term's (empty) type, P is Params or
  // const Params.
  template <class P, class F>
  static void for_each_term(P& p, F&& f) {
    for_each_index(p, f, std::index_sequence_for<Terms...>{});
  }

  // Pair i-j's load from the terms in E, given its geometry up to the overlap: the range terms,
  // then in contact the contact terms, apart `open`. Returns whether the contact spheres touch. A
  // pair in contact has history (h.values: the slot's history_size values). The pair loop calls
  // this for every pair within range.
  template <unsigned E>
  FILMDEM_PAIR_INLINE static bool evaluate(const Params& p, const PairSetup& s, PairGeometry& g,
                                           const PairBodies& b, ContactHistory& h, PairLoad& load) {
    evaluate_range<E>(p, s, g, load);
    if (g.overlap > 0) {
      evaluate_contact<E>(p, s, g, b, h, load);
      return true;
    }
    open<E>(h);
    return false;
  }
  // The range terms in E (at any separation within the list's cut-off; they keep no history).
  template <unsigned E>
  FILMDEM_PAIR_INLINE static void evaluate_range(const Params& p, const PairSetup& s,
                                                 const PairGeometry& g, PairLoad& load) {
    const PairKinematics k;
    ContactHistory none;
    apply<E, PairReach::range>(p, s, g, k, none, load, std::index_sequence_for<Terms...>{});
  }
  // The contact terms in E on a pair whose contact spheres overlap (g.overlap > 0); sets g.reff
  // and, where a term uses it, g.area.
  template <unsigned E>
  FILMDEM_PAIR_INLINE static void evaluate_contact(const Params& p, const PairSetup& s,
                                                   PairGeometry& g, const PairBodies& b,
                                                   ContactHistory& h, PairLoad& load) {
    PairKinematics k;
    g.reff = g.rci * g.rcj / (g.rci + g.rcj);
    if constexpr (uses<E>([](auto t) { return decltype(t)::uses_velocity; })) {
      k.arm_i = g.rci - s.lever_arm_shift * g.overlap;
      k.arm_j = g.rcj - s.lever_arm_shift * g.overlap;
      k.vrel = b.vi - b.vj - (k.arm_i * b.wi + k.arm_j * b.wj).cross(g.n);
      k.vn = k.vrel.dot(g.n);
    }
    if constexpr (uses<E>([](auto t) { return decltype(t)::uses_spin; })) k.wrel = b.wi - b.wj;
    if constexpr (uses<E>([](auto t) { return decltype(t)::uses_area; }))
      g.area = contact_area(g.rci, g.rcj, g.r);
    apply<E, PairReach::contact>(p, s, g, k, h, load, std::index_sequence_for<Terms...>{});
  }
  // The pair is beyond the cut-off or apart: the terms in E with history forget it (their values
  // set to zero; a pair without a slot has none).
  template <unsigned E>
  FILMDEM_PAIR_INLINE static void open(ContactHistory& h) {
    if (h.values == nullptr) return;
    (open_one<Terms, E>(h), ...);
  }

 private:
  template <unsigned E, class Flag>
  static constexpr bool uses(Flag flag) {
    return (((E & bits<Terms>()) != 0 && flag(Terms{})) || ...);
  }
  template <class P, class F, std::size_t... I>
  static void for_each_index(P& p, F& f, std::index_sequence<I...>) {
    (f(std::tuple_element_t<I, std::tuple<Terms...>>{}, std::get<I>(p)), ...);
  }
  template <unsigned E, PairReach R, std::size_t... I>
  FILMDEM_PAIR_INLINE static void apply(const Params& p, const PairSetup& s, const PairGeometry& g,
                                        const PairKinematics& k, ContactHistory& h, PairLoad& load,
                                        std::index_sequence<I...>) {
    (apply_one<std::tuple_element_t<I, std::tuple<Terms...>>, E, R>(std::get<I>(p), s, g, k, h,
                                                                    load),
     ...);
  }
  template <class T, unsigned E, PairReach R>
  FILMDEM_PAIR_INLINE static void apply_one(const typename T::Params& p, const PairSetup& s,
                                            const PairGeometry& g, const PairKinematics& k,
                                            ContactHistory& h, PairLoad& load) {
    if constexpr ((E & bits<T>()) != 0 && T::reach == R) {
      if constexpr (history_size_of<T>::value > 0) {
        ContactHistory own{h.values + history_offset<T>()};
        T::evaluate(p, s, g, k, own, load);
      } else {
        T::evaluate(p, s, g, k, h, load);
      }
    }
  }
  template <class T, unsigned E>
  FILMDEM_PAIR_INLINE static void open_one(ContactHistory& h) {
    if constexpr ((E & bits<T>()) != 0 && history_size_of<T>::value > 0)
      for (std::size_t v = 0; v < history_size_of<T>::value; ++v)
        h.values[history_offset<T>() + v] = 0.0;
  }
};

using PairTerms = PairTermList<TabulatedAdhesion, HertzRepulsion, NormalDamping, SlidingFriction,
                               RollingResistance>;

namespace effect {
constexpr unsigned pair_effects = PairTerms::all_bits;
constexpr unsigned all_effects = pair_effects | bridges | walls | drag;
static_assert(PairTerms::bits<TabulatedAdhesion>() == (capillary | solvation) &&
                  PairTerms::bits<HertzRepulsion>() == hertz &&
                  PairTerms::bits<NormalDamping>() == damping &&
                  PairTerms::bits<SlidingFriction>() == sliding &&
                  PairTerms::bits<RollingResistance>() == rolling,
              "the named pair effects are the registry's rows");
static_assert((pair_effects & (bridges | walls | drag)) == 0, "pair bits overlap the loops'");
}  // namespace effect

}  // namespace filmdem::dem
