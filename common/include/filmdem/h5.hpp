#pragma once
// Thin RAII layer over the HDF5 C API. Every read names the file and the dataset in its errors.
#include <hdf5.h>

#include <cstdint>
#include <string>
#include <vector>

namespace filmdem::h5 {

class Handle {
 public:
  Handle() = default;
  Handle(hid_t id, herr_t (*closer)(hid_t)) : id_(id), closer_(closer) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : id_(o.id_), closer_(o.closer_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = o.id_;
      closer_ = o.closer_;
      o.id_ = -1;
    }
    return *this;
  }
  ~Handle() { reset(); }
  void reset() {
    if (id_ >= 0 && closer_) closer_(id_);
    id_ = -1;
  }
  // Gives up ownership: the caller closes the id (and sees whether closing failed).
  hid_t release() {
    const hid_t id = id_;
    id_ = -1;
    return id;
  }
  hid_t get() const { return id_; }
  operator hid_t() const { return id_; }
  bool valid() const { return id_ >= 0; }

 private:
  hid_t id_ = -1;
  herr_t (*closer_)(hid_t) = nullptr;
};

// Silence HDF5's own error printing once per process; our messages replace it.
void quiet_hdf5_errors();

// Removes the temporaries (PATH.tmp.PID[.N]) that an interrupted write of PATH left behind, when
// the process that wrote them is gone. Returns how many were removed.
int remove_stale_temporaries(const std::string& path);

// A file opened for reading. `-` reads the whole of stdin into an in-memory image.
class Reader {
 public:
  explicit Reader(const std::string& path);
  // An HDF5 file image in memory (the bytes are copied), named `name` in messages.
  Reader(const std::string& name, const std::vector<char>& image);
  const std::string& path() const { return path_; }
  hid_t file() const { return file_; }
  bool exists(const std::string& object) const;
  bool is_group(const std::string& object) const;
  std::vector<std::string> children(const std::string& group) const;

  std::vector<hsize_t> shape(const std::string& dataset) const;
  // Reads a floating-point dataset (any precision) converted to double; `rank` is checked.
  std::vector<double> read_double(const std::string& dataset, int rank,
                                  std::vector<hsize_t>* dims = nullptr) const;
  // Reads slice `index` of the leading (frame) dimension: [T][...] -> [...]; `rank` is the slice
  // rank.
  std::vector<double> read_double_slice(const std::string& dataset, int rank, hsize_t index,
                                        std::vector<hsize_t>* dims = nullptr) const;
  std::vector<std::int64_t> read_int(const std::string& dataset, int rank,
                                     std::vector<hsize_t>* dims = nullptr) const;
  std::vector<std::int64_t> read_int_slice(const std::string& dataset, int rank, hsize_t index,
                                           std::vector<hsize_t>* dims = nullptr) const;

  bool has_attr(const std::string& object, const std::string& name) const;
  std::string attr_string(const std::string& object, const std::string& name) const;
  std::vector<std::string> attr_strings(const std::string& object, const std::string& name) const;
  std::vector<std::int64_t> attr_ints(const std::string& object, const std::string& name) const;
  double attr_double(const std::string& object, const std::string& name) const;
  std::vector<std::string> attr_names(const std::string& object) const;
  // The `unit` attribute converted to an SI factor; missing unit means SI.
  double unit_scale(const std::string& dataset, const char* expected_dimension_name, int length,
                    int mass, int time) const;

  [[noreturn]] void fail(const std::string& object, const std::string& what) const;

 private:
  std::string path_;
  Handle file_;
};

// A file being written. Writes go to an in-memory image or a temporary file; nothing appears at the
// final path until commit(). `-` writes the image to stdout on commit; an empty path keeps it for
// commit_to_image().
class Writer {
 public:
  explicit Writer(const std::string& path);
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;
  hid_t file() const { return file_; }
  // Creates the groups along `path` (like mkdir -p) and returns the last one.
  Handle group(const std::string& path);
  void write(const std::string& dataset, const double* data, const std::vector<hsize_t>& dims,
             const std::string& unit = "");
  void write(const std::string& dataset, const std::int64_t* data, const std::vector<hsize_t>& dims,
             const std::string& unit = "");
  void write(const std::string& dataset, const std::int8_t* data, const std::vector<hsize_t>& dims);
  void write_strings(const std::string& dataset, const std::vector<std::string>& values);
  // Chunked dataset with unlimited leading dimension, for time series that grow.
  void create_extendible(const std::string& dataset, hid_t type, const std::vector<hsize_t>& tail,
                         const std::string& unit = "");
  void append(const std::string& dataset, hid_t mem_type, const void* data);
  void attr(const std::string& object, const std::string& name, const std::string& value);
  void attr(const std::string& object, const std::string& name, const std::vector<std::string>& v);
  void attr(const std::string& object, const std::string& name, const std::vector<std::int64_t>& v);
  void attr(const std::string& object, const std::string& name, double value);
  // Flush, close and move into place (rename, or stdout for `-`). Without commit the output is
  // discarded when the Writer is destroyed.
  void commit();
  // With an empty path: flush and return the file image (a film sent to other ranks).
  std::vector<char> commit_to_image();
  // Commit to another path instead, in the same directory (the temporary file is renamed).
  void retarget(const std::string& path) { path_ = path; }

 private:
  std::string path_, temp_path_;
  Handle file_;
  // Flush, then the in-memory file's bytes (the writer is then done).
  std::vector<char> take_image(const std::string& where);
  bool in_memory_ = false, committed_ = false;  // in memory: `-` (stdout) or an image
};

}  // namespace filmdem::h5
