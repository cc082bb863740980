#pragma once
// Refusing work that cannot fit: a structure sized from the input (a cell grid, a table) is
// estimated before it is allocated, and a film that would need more than this machine has is
// refused with the estimate instead of failing with "out of memory" halfway.
#include <string>

namespace filmdem {

// Physical memory of this machine, bytes.
double physical_memory();

// This process's resident memory now and its peak so far (VmRSS, VmHWM of /proc/self/status),
// bytes; 0 where the system does not say.
double resident_memory();
double peak_resident_memory();

// Throws DataError "`what` would need N GB, this machine has M GB" when `bytes` exceeds 80% of it.
void require_memory(double bytes, const std::string& what);

}  // namespace filmdem
