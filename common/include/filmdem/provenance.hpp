#pragma once
// Provenance: each tool appends one entry to the chain it read, never rewriting earlier ones.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace filmdem {

struct ProvenanceEntry {
  std::string tool, version, command_line, start_time, end_time;
  std::int64_t seed = -1;  // -1: the tool used no randomness
  std::int64_t threads = 1;
  std::vector<std::string> inputs;
  std::map<std::string, std::string> settings;  // resolved settings of the tool
};

namespace h5 {
class Writer;
class Reader;
}  // namespace h5

// Writes the chain under /parameters/provenance/NNNN (and each tool's latest settings under
// /parameters/<tool>); reads it back.
void write_provenance(h5::Writer& w, const std::vector<ProvenanceEntry>& chain);
std::vector<ProvenanceEntry> read_provenance(const h5::Reader& r);

// ISO 8601 UTC time stamp of now.
std::string utc_now();

}  // namespace filmdem
