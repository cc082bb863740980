#pragma once
// Analyser results: printed as TSV (header + one row) or one JSON object on stdout, and written in
// full to an HDF5 results file (/results/<name> with units, plus the provenance chain).
#include <string>
#include <vector>

#include "filmdem/provenance.hpp"

namespace filmdem {

struct Results {
  struct Scalar {
    std::string key;
    double value;
    std::string unit;
  };
  struct Array {
    std::string key;
    std::vector<double> values;
    std::string unit;
  };
  std::vector<Scalar> scalars;                              // printed and written
  std::vector<std::pair<std::string, std::string>> labels;  // printed and written (text)
  std::vector<Array> arrays;                                // written only (and in --json)
  void add(const std::string& key, double value, const std::string& unit = "1") {
    scalars.push_back({key, value, unit});
  }
  void add_array(const std::string& key, std::vector<double> v, const std::string& unit = "1") {
    arrays.push_back({key, std::move(v), unit});
  }
};

std::string results_tsv(const Results& r);
std::string results_json(const Results& r, bool with_arrays);
void write_results(const std::string& path, const Results& r,
                   const std::vector<ProvenanceEntry>& chain);
// Prints the table (TSV or JSON text) on stdout, or on stderr when the results file itself goes
// to stdout (-o -), so that the two never mix.
void print_table(const std::string& text, const std::string& output);

}  // namespace filmdem
