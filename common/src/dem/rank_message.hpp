#pragma once
// Plain-data messages between ranks: the engine's migration, ghost and gather messages are
// values appended to a byte buffer and read back in the same order.
#include <cstring>
#include <vector>

#include "filmdem/error.hpp"

namespace filmdem::dem {

struct Packer {
  std::vector<char>& out;
  template <class T>
  void put(const T& v) {
    const std::size_t at = out.size();
    out.resize(at + sizeof(T));
    std::memcpy(out.data() + at, &v, sizeof(T));
  }
};

struct Unpacker {
  const std::vector<char>& in;
  std::size_t at = 0;
  template <class T>
  T get() {
    if (at + sizeof(T) > in.size()) throw DataError("internal error: truncated rank message");
    T v;
    std::memcpy(static_cast<void*>(&v), in.data() + at, sizeof(T));  // plain data (Eigen, PODs)
    at += sizeof(T);
    return v;
  }
  bool done() const { return at == in.size(); }
};

}  // namespace filmdem::dem
