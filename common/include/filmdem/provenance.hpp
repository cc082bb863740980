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

// ISO 8601 UTC time stamp of now.
std::string utc_now();

}  // namespace filmdem
