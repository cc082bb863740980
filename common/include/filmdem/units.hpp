#pragma once
// Parsing of H5MD `unit` attribute strings into SI scale factors.
#include <string>

namespace filmdem::units {

// Factor that converts a value expressed in `unit` to SI (e.g. "nm" -> 1e-9).
// Understands SI prefixes on m, s, g, N, Pa, J and the LAMMPS spellings "Angstrom", "A", "fs",
// "ps", composite units written as space-separated factors with integer powers ("m s-1", "nm ps-1",
// "kg m2"). An empty unit string means "already SI". Throws std::invalid_argument on anything else.
double to_si(const std::string& unit);

// Physical dimension of a unit as exponents of (m, kg, s); used to check that a length dataset
// carries a length unit.
struct Dimension {
  int length = 0, mass = 0, time = 0;
  bool operator==(const Dimension& o) const {
    return length == o.length && mass == o.mass && time == o.time;
  }
};
Dimension dimension(const std::string& unit);

}  // namespace filmdem::units

namespace filmdem {
// A length for messages, in the unit a user reads: "4.5 nm", "1.2 um", "3 m".
std::string length_text(double metres);
// A pressure for messages: "0.4 MPa", "12 kPa".
std::string pressure_text(double pascals);
}  // namespace filmdem
