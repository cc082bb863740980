#pragma once
// Refusing work that cannot fit: a structure sized from the input (a cell grid, a table) is
// estimated before it is allocated, and a film that would need more than this machine has is
// refused with the estimate instead of failing with "out of memory" halfway.
#include <string>

namespace filmdem {

// Physical memory of this machine, bytes.
double physical_memory();

// Throws DataError "`what` would need N GB, this machine has M GB" when `bytes` exceeds 80% of it.
void require_memory(double bytes, const std::string& what);

}  // namespace filmdem
