// The MPI communicator (built with -DFILMDEM_MPI=ON).
#include <mpi.h>

#include <cstdlib>
#include <stdexcept>

#include "filmdem/dem/communicator.hpp"

namespace filmdem::dem {
namespace {

bool aborting_enabled = false;

class MpiCommunicator final : public Communicator {
 public:
  MpiCommunicator() {
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  }
  ~MpiCommunicator() override { MPI_Finalize(); }
  int size() const override { return size_; }
  int rank() const override { return rank_; }
  double max(double x) const override {
    double out = x;
    const double t0 = MPI_Wtime();
    MPI_Allreduce(&x, &out, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
    wait_ += MPI_Wtime() - t0;
    return out;
  }
  void sum(std::vector<double>& v) const override {
    // Reduce then broadcast (not Allreduce): every rank gets the root's bits.
    std::vector<double> out(v.size());
    const double t0 = MPI_Wtime();
    MPI_Reduce(v.data(), out.data(), static_cast<int>(v.size()), MPI_DOUBLE, MPI_SUM, 0,
               MPI_COMM_WORLD);
    if (rank_ == 0) v = out;
    MPI_Bcast(v.data(), static_cast<int>(v.size()), MPI_DOUBLE, 0, MPI_COMM_WORLD);
    wait_ += MPI_Wtime() - t0;
  }
  void exchange(const std::vector<std::vector<char>>& send,
                std::vector<std::vector<char>>& recv) const override {
    std::vector<long long> out(size_), in(size_);
    for (int r = 0; r < size_; ++r) out[r] = static_cast<long long>(send[r].size());
    const double t0 = MPI_Wtime();
    MPI_Alltoall(out.data(), 1, MPI_LONG_LONG, in.data(), 1, MPI_LONG_LONG, MPI_COMM_WORLD);
    recv.assign(size_, {});
    for (int r = 0; r < size_; ++r) recv[r].resize(static_cast<std::size_t>(in[r]));
    transfer(send, recv);
    wait_ += MPI_Wtime() - t0;
  }
  void exchange_known(const std::vector<std::vector<char>>& send,
                      std::vector<std::vector<char>>& recv) const override {
    const double t0 = MPI_Wtime();
    transfer(send, recv);
    wait_ += MPI_Wtime() - t0;
    for (const auto& s : send) bytes_ += static_cast<double>(s.size());
  }
  void broadcast(std::vector<char>& bytes) const override {
    long long n = static_cast<long long>(bytes.size());
    MPI_Bcast(&n, 1, MPI_LONG_LONG, 0, MPI_COMM_WORLD);
    bytes.resize(static_cast<std::size_t>(n));
    chunked(bytes.data(), bytes.size(),
            [](char* p, int c) { MPI_Bcast(p, c, MPI_BYTE, 0, MPI_COMM_WORLD); });
  }
  std::vector<std::vector<char>> gather(const std::vector<char>& mine) const override {
    std::vector<std::vector<char>> all;
    if (rank_ == 0) {
      all.resize(size_);
      all[0] = mine;
      for (int r = 1; r < size_; ++r) {
        long long n = 0;
        MPI_Recv(&n, 1, MPI_LONG_LONG, r, 1, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        all[r].resize(static_cast<std::size_t>(n));
        chunked(all[r].data(), all[r].size(), [r](char* p, int c) {
          MPI_Recv(p, c, MPI_BYTE, r, 2, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        });
      }
    } else {
      long long n = static_cast<long long>(mine.size());
      MPI_Send(&n, 1, MPI_LONG_LONG, 0, 1, MPI_COMM_WORLD);
      chunked(const_cast<char*>(mine.data()), mine.size(),
              [](char* p, int c) { MPI_Send(p, c, MPI_BYTE, 0, 2, MPI_COMM_WORLD); });
    }
    return all;
  }
  void gather_blocks(
      const std::function<bool(std::vector<char>&)>& next,
      const std::function<void(int, const std::vector<char>&)>& take) const override {
    std::vector<char> block;
    if (rank_ == 0) {
      while (next(block)) take(0, block);
      for (int r = 1; r < size_; ++r)
        for (;;) {  // blocks until an empty one
          long long n = 0;
          MPI_Recv(&n, 1, MPI_LONG_LONG, r, 3, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
          if (n == 0) break;
          block.resize(static_cast<std::size_t>(n));
          chunked(block.data(), block.size(), [r](char* p, int c) {
            MPI_Recv(p, c, MPI_BYTE, r, 4, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
          });
          take(r, block);
        }
    } else {
      for (;;) {
        const bool more = next(block);
        long long n = more ? static_cast<long long>(block.size()) : 0;
        MPI_Send(&n, 1, MPI_LONG_LONG, 0, 3, MPI_COMM_WORLD);
        if (!more) break;
        chunked(block.data(), block.size(),
                [](char* p, int c) { MPI_Send(p, c, MPI_BYTE, 0, 4, MPI_COMM_WORLD); });
      }
    }
  }
  std::vector<char> scatter(const std::function<std::vector<char>(int)>& make) const override {
    if (rank_ == 0) {
      for (int r = 1; r < size_; ++r) {
        std::vector<char> bytes = make(r);
        long long n = static_cast<long long>(bytes.size());
        MPI_Send(&n, 1, MPI_LONG_LONG, r, 5, MPI_COMM_WORLD);
        if (n > 0)
          chunked(bytes.data(), bytes.size(),
                  [r](char* p, int c) { MPI_Send(p, c, MPI_BYTE, r, 6, MPI_COMM_WORLD); });
      }
      return make(0);
    }
    long long n = 0;
    MPI_Recv(&n, 1, MPI_LONG_LONG, 0, 5, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    std::vector<char> bytes(static_cast<std::size_t>(n));
    if (n > 0)
      chunked(bytes.data(), bytes.size(), [](char* p, int c) {
        MPI_Recv(p, c, MPI_BYTE, 0, 6, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      });
    return bytes;
  }
  double bytes_exchanged() const override { return bytes_; }
  double seconds_waiting() const override { return wait_; }

 private:
  // MPI counts are int: messages over 1 GiB go in pieces.
  template <class F>
  static void chunked(char* p, std::size_t n, F&& f) {
    constexpr std::size_t piece = std::size_t(1) << 30;
    do {
      const std::size_t c = std::min(n, piece);
      f(p, static_cast<int>(c));
      p += c;
      n -= c;
    } while (n > 0);
  }
  void transfer(const std::vector<std::vector<char>>& send,
                std::vector<std::vector<char>>& recv) const {
    std::vector<MPI_Request> req;
    for (int r = 0; r < size_; ++r)
      if (r != rank_ && !recv[r].empty()) {
        req.emplace_back();
        MPI_Irecv(recv[r].data(), static_cast<int>(recv[r].size()), MPI_BYTE, r, 3, MPI_COMM_WORLD,
                  &req.back());
      }
    for (int r = 0; r < size_; ++r)
      if (r != rank_ && !send[r].empty()) {
        req.emplace_back();
        MPI_Isend(send[r].data(), static_cast<int>(send[r].size()), MPI_BYTE, r, 3, MPI_COMM_WORLD,
                  &req.back());
      }
    if (!send[rank_].empty()) recv[rank_] = send[rank_];
    MPI_Waitall(static_cast<int>(req.size()), req.data(), MPI_STATUSES_IGNORE);
  }
  int size_ = 1, rank_ = 0;
  mutable double bytes_ = 0, wait_ = 0;
};

}  // namespace

std::shared_ptr<Communicator> start_parallel(int& argc, char**& argv) {
  int provided = 0;
  // Only the main thread calls MPI (OpenMP regions never do).
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (size == 1) {  // one rank: the serial engine, no MPI from here on
    MPI_Finalize();
    return nullptr;
  }
  aborting_enabled = true;
  return std::make_shared<MpiCommunicator>();
}

void fatal_exit(int code) {
  if (aborting_enabled) MPI_Abort(MPI_COMM_WORLD, code);
}

}  // namespace filmdem::dem
