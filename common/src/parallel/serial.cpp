// The build without MPI: every run is one process.
#include "filmdem/dem/communicator.hpp"

namespace filmdem::dem {

std::shared_ptr<Communicator> start_parallel(int&, char**&) {
  return nullptr;
}

void fatal_exit(int) {}

}  // namespace filmdem::dem
