#include "filmdem/memory_limit.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "filmdem/error.hpp"

namespace filmdem {

double physical_memory() {
  const long pages = sysconf(_SC_PHYS_PAGES), size = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && size > 0 ? static_cast<double>(pages) * static_cast<double>(size) : 1e12;
}

namespace {
double status_kb(const char* key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  const std::string k = key;
  while (std::getline(in, line))
    if (line.compare(0, k.size(), k) == 0) return 1024.0 * std::atof(line.c_str() + k.size());
  return 0;
}
}  // namespace

double resident_memory() {
  return status_kb("VmRSS:");
}
double peak_resident_memory() {
  return status_kb("VmHWM:");
}

void require_memory(double bytes, const std::string& what) {
  const double have = physical_memory();
  if (!(bytes <= 0.8 * have)) {
    char buf[160];
    std::snprintf(buf, sizeof buf, " would need %.3g GB of memory; this machine has %.3g GB",
                  bytes / 1e9, have / 1e9);
    throw DataError(what + buf);
  }
}

}  // namespace filmdem
