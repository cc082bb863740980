#pragma once
// Plain-data messages between ranks: the engine's migration, ghost and gather messages are
// values appended to a byte buffer and read back in the same order.
#include <cstdint>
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
  // A vector of plain data: its length, then its elements.
  template <class T>
  void put_vector(const std::vector<T>& v) {
    put(static_cast<std::uint64_t>(v.size()));
    const std::size_t at = out.size();
    out.resize(at + v.size() * sizeof(T));
    if (!v.empty())
      std::memcpy(out.data() + at, static_cast<const void*>(v.data()), v.size() * sizeof(T));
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
  template <class T>
  std::vector<T> get_vector() {
    const auto n = static_cast<std::size_t>(get<std::uint64_t>());
    if (n > (in.size() - at) / sizeof(T)) throw DataError("internal error: truncated rank message");
    std::vector<T> v(n);
    if (n) std::memcpy(static_cast<void*>(v.data()), in.data() + at, n * sizeof(T));
    at += n * sizeof(T);
    return v;
  }
  bool done() const { return at == in.size(); }
};

}  // namespace filmdem::dem
