#pragma once
// What the engine needs from the other processes of a distributed run: deterministic reductions
// and byte exchanges between ranks. The MPI implementation is built with -DFILMDEM_MPI=ON; without
// it start_parallel() returns null and every stage runs in one process. Reductions return the same
// bits on every rank (reduced in rank order on rank 0, then broadcast): the protocol's stop
// criteria are then decided identically everywhere.
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace filmdem::dem {

class Communicator {
 public:
  virtual ~Communicator() = default;
  virtual int size() const = 0;
  virtual int rank() const = 0;
  bool root() const { return rank() == 0; }
  virtual double max(double x) const = 0;
  virtual void sum(std::vector<double>& values) const = 0;  // element-wise, in place
  // send[r] goes to rank r; recv[r] is what rank r sent here (sizes exchanged first).
  virtual void exchange(const std::vector<std::vector<char>>& send,
                        std::vector<std::vector<char>>& recv) const = 0;
  // The same, when every rank knows how many bytes it receives from each (recv[r] pre-sized):
  // only the non-empty messages travel (the per-step ghost update).
  virtual void exchange_known(const std::vector<std::vector<char>>& send,
                              std::vector<std::vector<char>>& recv) const = 0;
  virtual void broadcast(std::vector<char>& bytes) const = 0;  // from rank 0
  // Rank 0 gets every rank's bytes (its own included), in rank order; the others get nothing.
  virtual std::vector<std::vector<char>> gather(const std::vector<char>& mine) const = 0;
  // The same in blocks: every rank produces its blocks with next(block) until it returns false,
  // and rank 0 calls take(r, block) for each as it comes, rank by rank in rank order (its own
  // first), holding one block at a time (a film assembled for output).
  virtual void gather_blocks(
      const std::function<bool(std::vector<char>&)>& next,
      const std::function<void(int, const std::vector<char>&)>& take) const = 0;
  // The reverse: rank 0 makes each rank's bytes with make(rank) and sends them, one rank at a
  // time (holding one message beside what it keeps), and every rank returns its own (rank 0's
  // made last). A film read on rank 0 handed out in shares.
  virtual std::vector<char> scatter(const std::function<std::vector<char>(int)>& make) const = 0;
  // Bytes moved by exchange_known since construction (for the scaling report).
  virtual double bytes_exchanged() const = 0;
  // Seconds spent in exchanges and reductions (waiting for the other ranks included): the time
  // a rank did not compute.
  virtual double seconds_waiting() const = 0;
};

// Starts the parallel runtime when the program runs under mpirun/srun with more than one rank
// (null otherwise: one process, no MPI calls on the way). The returned object ends it on
// destruction. An error on one rank then aborts all of them (see fatal_exit).
std::shared_ptr<Communicator> start_parallel(int& argc, char**& argv);

// Called by the tools when they exit with an error: in a parallel run the other ranks would wait
// forever for a rank that has left, so the whole job is aborted with `code`.
void fatal_exit(int code);

}  // namespace filmdem::dem
