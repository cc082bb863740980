#include "filmdem/h5.hpp"

#include <dirent.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <iterator>
#include <random>
#include <sstream>
#include <stdexcept>

#include "filmdem/error.hpp"
#include "filmdem/units.hpp"

namespace filmdem::h5 {
namespace {

std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> parts;
  std::stringstream ss(path);
  std::string item;
  while (std::getline(ss, item, '/'))
    if (!item.empty()) parts.push_back(item);
  return parts;
}

std::string parent_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos || slash == 0 ? "/" : path.substr(0, slash);
}

Handle open_dataset(const Reader& r, const std::string& name) {
  if (!r.exists(name)) r.fail(name, "missing dataset");
  hid_t id = H5Dopen2(r.file(), name.c_str(), H5P_DEFAULT);
  if (id < 0) r.fail(name, "is not a dataset");
  return Handle(id, H5Dclose);
}

std::vector<hsize_t> dataset_dims(hid_t dset) {
  Handle space(H5Dget_space(dset), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> dims(rank > 0 ? rank : 0);
  if (rank > 0) H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  return dims;
}

std::string dims_text(const std::vector<hsize_t>& dims) {
  std::string s = "[";
  for (std::size_t i = 0; i < dims.size(); ++i) s += (i ? "][" : "") + std::to_string(dims[i]);
  return s + "]";
}

template <class T>
std::vector<T> read_checked(const Reader& r, const std::string& name, int rank, H5T_class_t cls,
                            hid_t mem_type, const hsize_t* slice, std::vector<hsize_t>* out_dims) {
  Handle d = open_dataset(r, name);
  Handle ftype(H5Dget_type(d), H5Tclose);
  if (H5Tget_class(ftype) != cls)
    r.fail(name, cls == H5T_FLOAT ? "wrong type (expected floating point)"
                                  : "wrong type (expected integer)");
  std::vector<hsize_t> dims = dataset_dims(d);
  const int file_rank = rank + (slice ? 1 : 0);  // a slice drops the leading (frame) dimension
  if (static_cast<int>(dims.size()) != file_rank)
    r.fail(name,
           "wrong shape " + dims_text(dims) + " (expected rank " + std::to_string(file_rank) + ")");
  Handle fspace(H5Dget_space(d), H5Sclose);
  Handle mspace;
  if (slice) {
    if (*slice >= dims[0])
      r.fail(name, "frame " + std::to_string(*slice) + " out of range (" + std::to_string(dims[0]) +
                       " frames)");
    std::vector<hsize_t> start(dims.size(), 0), count = dims;
    start[0] = *slice;
    count[0] = 1;
    H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr);
    dims.erase(dims.begin());
    std::vector<hsize_t> mdims = dims.empty() ? std::vector<hsize_t>{1} : dims;
    mspace =
        Handle(H5Screate_simple(static_cast<int>(mdims.size()), mdims.data(), nullptr), H5Sclose);
  }
  hsize_t total = 1;
  for (hsize_t v : dims) total *= v;
  std::vector<T> data(total);
  if (total > 0 && H5Dread(d, mem_type, slice ? mspace.get() : H5S_ALL,
                           slice ? fspace.get() : H5S_ALL, H5P_DEFAULT, data.data()) < 0)
    r.fail(name, "cannot be read");
  if (out_dims) *out_dims = dims;
  return data;
}

Handle open_attr(const Reader& r, const std::string& object, const std::string& name) {
  if (!r.has_attr(object, name)) r.fail(object, "missing attribute '" + name + "'");
  return Handle(H5Aopen_by_name(r.file(), object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT),
                H5Aclose);
}

// The system's reason for the innermost failure on HDF5's error stack (its file drivers record
// errno's text, e.g. "No space left on device"), as ": reason", or "" when it names none.
herr_t find_system_reason(unsigned, const H5E_error2_t* e, void* data) {
  auto* reason = static_cast<std::string*>(data);
  if (!reason->empty() || e->desc == nullptr) return 0;
  const std::string d = e->desc, key = "error message = '";
  const auto k = d.find(key);
  if (k != std::string::npos) {
    const auto end = d.find('\'', k + key.size());
    *reason = d.substr(k + key.size(), end == std::string::npos ? end : end - k - key.size());
  }
  return 0;
}

std::string system_reason() {
  std::string reason;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, find_system_reason, &reason);
  return reason.empty() ? "" : ": " + reason;
}

DataError write_failure(const std::string& path, const std::string& what) {
  return DataError(path + ": " + what + system_reason());
}

std::string temp_name_for(const std::string& path) {
  std::random_device rd;
  return path + ".tmp." + std::to_string(getpid()) + "." + std::to_string(rd() % 1000000);
}

}  // namespace

int remove_stale_temporaries(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const std::string folder = slash == std::string::npos ? "." : path.substr(0, slash + 1);
  const std::string prefix = (slash == std::string::npos ? path : path.substr(slash + 1)) + ".tmp.";
  DIR* dir = opendir(folder.c_str());
  if (!dir) return 0;
  int removed = 0;
  while (const dirent* d = readdir(dir)) {
    const std::string name = d->d_name;
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    char* end = nullptr;
    const long pid = std::strtol(name.c_str() + prefix.size(), &end, 10);
    if (end == name.c_str() + prefix.size() || (*end != '\0' && *end != '.') || pid <= 0) continue;
    if (pid == getpid() || kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;
    const std::string full = (slash == std::string::npos ? "" : folder) + name;
    if (std::remove(full.c_str()) == 0) ++removed;
  }
  closedir(dir);
  return removed;
}

void quiet_hdf5_errors() {
  static bool done = false;
  // No library shutdown at exit: after a write that failed (a full disk) HDF5 1.10 keeps the
  // file half closed, and closing it again at exit crashes. Our Writers remove their temporaries.
  if (done) return;
  H5dont_atexit();
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  done = true;
}

Reader::Reader(const std::string& path) : path_(path == "-" ? "<stdin>" : path) {
  quiet_hdf5_errors();
  if (path == "-") {
    if (isatty(STDIN_FILENO))
      throw DataError("<stdin>: is a terminal, expected an HDF5 file image");
    std::vector<char> image((std::istreambuf_iterator<char>(std::cin)),
                            std::istreambuf_iterator<char>());
    if (image.empty()) throw DataError("<stdin>: empty input, expected an HDF5 file");
    Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
    H5Pset_fapl_core(fapl, 1 << 20, 0);
    H5Pset_file_image(fapl, image.data(), image.size());
    hid_t f = H5Fopen("filmdem-stdin", H5F_ACC_RDONLY, fapl);
    if (f < 0) throw DataError("<stdin>: not an HDF5 file");
    file_ = Handle(f, H5Fclose);
    return;
  }
  if (access(path.c_str(), R_OK) != 0)
    throw DataError(path + ": cannot open: " + std::strerror(errno));
  if (H5Fis_hdf5(path.c_str()) <= 0) throw DataError(path + ": not an HDF5 file");
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) throw DataError(path + ": cannot open as HDF5");
  file_ = Handle(f, H5Fclose);
}

Reader::Reader(const std::string& name, const std::vector<char>& image) : path_(name) {
  quiet_hdf5_errors();
  if (image.empty()) throw DataError(name + ": empty, expected an HDF5 file");
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  H5Pset_fapl_core(fapl, 1 << 20, 0);
  H5Pset_file_image(fapl, const_cast<char*>(image.data()), image.size());
  hid_t f = H5Fopen("filmdem-image", H5F_ACC_RDONLY, fapl);
  if (f < 0) throw DataError(name + ": not an HDF5 file");
  file_ = Handle(f, H5Fclose);
}

void Reader::fail(const std::string& object, const std::string& what) const {
  throw DataError(path_ + ": " + object + ": " + what);
}

bool Reader::exists(const std::string& object) const {
  std::string partial;
  for (const auto& part : split_path(object)) {
    partial += "/" + part;
    if (H5Lexists(file_, partial.c_str(), H5P_DEFAULT) <= 0) return false;
    if (H5Oexists_by_name(file_, partial.c_str(), H5P_DEFAULT) <= 0) return false;
  }
  return true;
}

bool Reader::is_group(const std::string& object) const {
  if (!exists(object)) return false;
  H5O_info_t info;
  if (H5Oget_info_by_name(file_, object.c_str(), &info, H5P_DEFAULT) < 0) return false;
  return info.type == H5O_TYPE_GROUP;
}

std::vector<std::string> Reader::children(const std::string& group) const {
  std::vector<std::string> names;
  if (!is_group(group)) return names;
  Handle g(H5Gopen2(file_, group.c_str(), H5P_DEFAULT), H5Gclose);
  H5G_info_t info;
  H5Gget_info(g, &info);
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t len =
        H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    std::string name(static_cast<std::size_t>(len), '\0');
    H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), name.size() + 1,
                       H5P_DEFAULT);
    names.push_back(name);
  }
  return names;
}

std::vector<hsize_t> Reader::shape(const std::string& dataset) const {
  Handle d = open_dataset(*this, dataset);
  return dataset_dims(d);
}

std::vector<double> Reader::read_double(const std::string& dataset, int rank,
                                        std::vector<hsize_t>* dims) const {
  return read_checked<double>(*this, dataset, rank, H5T_FLOAT, H5T_NATIVE_DOUBLE, nullptr, dims);
}
std::vector<double> Reader::read_double_slice(const std::string& dataset, int rank, hsize_t index,
                                              std::vector<hsize_t>* dims) const {
  return read_checked<double>(*this, dataset, rank, H5T_FLOAT, H5T_NATIVE_DOUBLE, &index, dims);
}
std::vector<std::int64_t> Reader::read_int(const std::string& dataset, int rank,
                                           std::vector<hsize_t>* dims) const {
  return read_checked<std::int64_t>(*this, dataset, rank, H5T_INTEGER, H5T_NATIVE_INT64, nullptr,
                                    dims);
}
std::vector<std::int64_t> Reader::read_int_slice(const std::string& dataset, int rank,
                                                 hsize_t index, std::vector<hsize_t>* dims) const {
  return read_checked<std::int64_t>(*this, dataset, rank, H5T_INTEGER, H5T_NATIVE_INT64, &index,
                                    dims);
}

bool Reader::has_attr(const std::string& object, const std::string& name) const {
  if (!exists(object) && object != "/") return false;
  return H5Aexists_by_name(file_, object.c_str(), name.c_str(), H5P_DEFAULT) > 0;
}

std::vector<std::string> Reader::attr_strings(const std::string& object,
                                              const std::string& name) const {
  Handle a = open_attr(*this, object, name);
  Handle ftype(H5Aget_type(a), H5Tclose);
  if (H5Tget_class(ftype) != H5T_STRING) fail(object, "attribute '" + name + "' is not a string");
  Handle space(H5Aget_space(a), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  std::vector<std::string> out;
  if (H5Tis_variable_str(ftype) > 0) {
    std::vector<char*> ptrs(static_cast<std::size_t>(n), nullptr);
    Handle mtype(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mtype, H5T_VARIABLE);
    H5Tset_cset(mtype, H5Tget_cset(ftype));
    if (H5Aread(a, mtype, ptrs.data()) < 0) fail(object, "attribute '" + name + "' unreadable");
    for (char* p : ptrs) out.emplace_back(p ? p : "");
    H5Dvlen_reclaim(mtype, space, H5P_DEFAULT, ptrs.data());
  } else {
    const std::size_t len = H5Tget_size(ftype);
    std::vector<char> buf(len * static_cast<std::size_t>(n) + 1, '\0');
    if (H5Aread(a, ftype, buf.data()) < 0) fail(object, "attribute '" + name + "' unreadable");
    for (hssize_t i = 0; i < n; ++i) {
      std::string s(buf.data() + i * len, len);
      s.erase(std::find(s.begin(), s.end(), '\0'), s.end());
      while (!s.empty() && s.back() == ' ') s.pop_back();
      out.push_back(s);
    }
  }
  return out;
}

std::string Reader::attr_string(const std::string& object, const std::string& name) const {
  auto v = attr_strings(object, name);
  if (v.size() != 1) fail(object, "attribute '" + name + "' is not a single string");
  return v[0];
}

std::vector<std::int64_t> Reader::attr_ints(const std::string& object,
                                            const std::string& name) const {
  Handle a = open_attr(*this, object, name);
  Handle ftype(H5Aget_type(a), H5Tclose);
  if (H5Tget_class(ftype) != H5T_INTEGER) fail(object, "attribute '" + name + "' is not integer");
  Handle space(H5Aget_space(a), H5Sclose);
  std::vector<std::int64_t> v(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
  H5Aread(a, H5T_NATIVE_INT64, v.data());
  return v;
}

double Reader::attr_double(const std::string& object, const std::string& name) const {
  Handle a = open_attr(*this, object, name);
  Handle ftype(H5Aget_type(a), H5Tclose);
  const auto cls = H5Tget_class(ftype);
  if (cls != H5T_FLOAT && cls != H5T_INTEGER) fail(object, "attribute '" + name + "' not numeric");
  double v = 0;
  H5Aread(a, H5T_NATIVE_DOUBLE, &v);
  return v;
}

std::vector<std::string> Reader::attr_names(const std::string& object) const {
  std::vector<std::string> names;
  H5O_info_t info;
  if (H5Oget_info_by_name(file_, object.c_str(), &info, H5P_DEFAULT) < 0) return names;
  for (hsize_t i = 0; i < info.num_attrs; ++i) {
    const ssize_t len = H5Aget_name_by_idx(file_, object.c_str(), H5_INDEX_NAME, H5_ITER_INC, i,
                                           nullptr, 0, H5P_DEFAULT);
    std::string name(static_cast<std::size_t>(len), '\0');
    H5Aget_name_by_idx(file_, object.c_str(), H5_INDEX_NAME, H5_ITER_INC, i, name.data(),
                       name.size() + 1, H5P_DEFAULT);
    names.push_back(name);
  }
  return names;
}

double Reader::unit_scale(const std::string& dataset, const char* expected, int length, int mass,
                          int time) const {
  if (!has_attr(dataset, "unit")) return 1.0;
  const std::string unit = attr_string(dataset, "unit");
  try {
    if (!(units::dimension(unit) == units::Dimension{length, mass, time}))
      fail(dataset, "unit '" + unit + "' is not a " + expected);
    return units::to_si(unit);
  } catch (const std::invalid_argument& e) {
    fail(dataset, e.what());
  }
}

// ---------------------------------------------------------------- Writer

Writer::Writer(const std::string& path) : path_(path) {
  quiet_hdf5_errors();
  hid_t f;
  if (path == "-" || path.empty()) {  // empty: an image for commit_to_image()
    if (!path.empty() && isatty(STDOUT_FILENO))
      throw UsageError(
          "refusing to write binary HDF5 to a terminal; redirect stdout or use -o FILE");
    in_memory_ = true;
    Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
    H5Pset_fapl_core(fapl, 1 << 22, 0);
    f = H5Fcreate("filmdem-stdout", H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  } else {
    temp_path_ = temp_name_for(path);
    f = H5Fcreate(temp_path_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  }
  if (f < 0) {
    const DataError err = write_failure(path, "cannot create output file");
    if (!temp_path_.empty()) std::remove(temp_path_.c_str());  // created, then its header failed
    throw err;
  }
  file_ = Handle(f, H5Fclose);
}

Writer::~Writer() {
  if (!committed_) {
    file_.reset();
    if (!temp_path_.empty()) std::remove(temp_path_.c_str());
  }
}

Handle Writer::group(const std::string& path) {
  std::string partial;
  Handle g(H5Gopen2(file_, "/", H5P_DEFAULT), H5Gclose);
  for (const auto& part : split_path(path)) {
    partial += "/" + part;
    hid_t id = H5Lexists(file_, partial.c_str(), H5P_DEFAULT) > 0
                   ? H5Gopen2(file_, partial.c_str(), H5P_DEFAULT)
                   : H5Gcreate2(file_, partial.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (id < 0) throw write_failure(path_, "cannot create group " + partial);
    g = Handle(id, H5Gclose);
  }
  return g;
}

namespace {
void write_raw(Writer& w, const std::string& path_name, const std::string& dataset, hid_t ftype,
               hid_t mtype, const void* data, const std::vector<hsize_t>& dims) {
  w.group(parent_of(dataset));
  Handle space(dims.empty() ? H5Screate(H5S_SCALAR)
                            : H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
               H5Sclose);
  Handle d(
      H5Dcreate2(w.file(), dataset.c_str(), ftype, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
      H5Dclose);
  if (!d.valid()) throw write_failure(path_name, "cannot create dataset " + dataset);
  hsize_t total = 1;
  for (hsize_t v : dims) total *= v;
  if (total > 0 && H5Dwrite(d, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    throw write_failure(path_name, "cannot write dataset " + dataset);
}
}  // namespace

void Writer::write(const std::string& dataset, const double* data, const std::vector<hsize_t>& dims,
                   const std::string& unit) {
  write_raw(*this, path_, dataset, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, data, dims);
  if (!unit.empty()) attr(dataset, "unit", unit);
}
void Writer::write(const std::string& dataset, const std::int64_t* data,
                   const std::vector<hsize_t>& dims, const std::string& unit) {
  write_raw(*this, path_, dataset, H5T_STD_I64LE, H5T_NATIVE_INT64, data, dims);
  if (!unit.empty()) attr(dataset, "unit", unit);
}
void Writer::write(const std::string& dataset, const std::int8_t* data,
                   const std::vector<hsize_t>& dims) {
  write_raw(*this, path_, dataset, H5T_STD_I8LE, H5T_NATIVE_INT8, data, dims);
}
void Writer::write_strings(const std::string& dataset, const std::vector<std::string>& values) {
  std::vector<const char*> ptrs;
  for (const auto& s : values) ptrs.push_back(s.c_str());
  Handle t(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(t, H5T_VARIABLE);
  H5Tset_cset(t, H5T_CSET_UTF8);
  write_raw(*this, path_, dataset, t, t, ptrs.data(), {values.size()});
}

void Writer::create_extendible(const std::string& dataset, hid_t type,
                               const std::vector<hsize_t>& tail, const std::string& unit) {
  group(parent_of(dataset));
  std::vector<hsize_t> dims{0}, maxdims{H5S_UNLIMITED}, chunk{1};
  hsize_t row = 1;
  for (hsize_t v : tail) {
    dims.push_back(v);
    maxdims.push_back(v);
    chunk.push_back(v);
    row *= v;
  }
  // Chunks of about 64 KiB: time series get many rows per chunk, frames one row each.
  chunk[0] = std::max<hsize_t>(1, 65536 / (8 * std::max<hsize_t>(row, 1)));
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), maxdims.data()),
               H5Sclose);
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  H5Pset_chunk(dcpl, static_cast<int>(chunk.size()), chunk.data());
  Handle d(H5Dcreate2(file_, dataset.c_str(), type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT),
           H5Dclose);
  if (!d.valid()) throw write_failure(path_, "cannot create dataset " + dataset);
  if (!unit.empty()) attr(dataset, "unit", unit);
}

void Writer::append(const std::string& dataset, hid_t mem_type, const void* data) {
  Handle d(H5Dopen2(file_, dataset.c_str(), H5P_DEFAULT), H5Dclose);
  if (!d.valid()) throw DataError(path_ + ": no dataset " + dataset + " to append to");
  std::vector<hsize_t> dims = dataset_dims(d);
  std::vector<hsize_t> start(dims.size(), 0), count = dims;
  start[0] = dims[0];
  count[0] = 1;
  dims[0] += 1;
  H5Dset_extent(d, dims.data());
  Handle fspace(H5Dget_space(d), H5Sclose);
  H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr);
  Handle mspace(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr), H5Sclose);
  if (H5Dwrite(d, mem_type, mspace, fspace, H5P_DEFAULT, data) < 0)
    throw write_failure(path_, "cannot append to " + dataset);
}

namespace {
Handle open_or_replace_attr(hid_t file, const std::string& object, const std::string& name,
                            hid_t type, hid_t space) {
  if (H5Aexists_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT) > 0)
    H5Adelete_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT);
  return Handle(H5Acreate_by_name(file, object.c_str(), name.c_str(), type, space, H5P_DEFAULT,
                                  H5P_DEFAULT, H5P_DEFAULT),
                H5Aclose);
}
}  // namespace

void Writer::attr(const std::string& object, const std::string& name, const std::string& value) {
  Handle t(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(t, H5T_VARIABLE);
  H5Tset_cset(t, H5T_CSET_UTF8);
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle a = open_or_replace_attr(file_, object, name, t, space);
  const char* p = value.c_str();
  H5Awrite(a, t, &p);
}
void Writer::attr(const std::string& object, const std::string& name,
                  const std::vector<std::string>& v) {
  Handle t(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(t, H5T_VARIABLE);
  H5Tset_cset(t, H5T_CSET_UTF8);
  hsize_t n = v.size();
  Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  Handle a = open_or_replace_attr(file_, object, name, t, space);
  std::vector<const char*> ptrs;
  for (const auto& s : v) ptrs.push_back(s.c_str());
  H5Awrite(a, t, ptrs.data());
}
void Writer::attr(const std::string& object, const std::string& name,
                  const std::vector<std::int64_t>& v) {
  hsize_t n = v.size();
  Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  Handle a = open_or_replace_attr(file_, object, name, H5T_STD_I64LE, space);
  H5Awrite(a, H5T_NATIVE_INT64, v.data());
}
void Writer::attr(const std::string& object, const std::string& name, double value) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle a = open_or_replace_attr(file_, object, name, H5T_IEEE_F64LE, space);
  H5Awrite(a, H5T_NATIVE_DOUBLE, &value);
}

std::vector<char> Writer::take_image(const std::string& where) {
  if (H5Fflush(file_, H5F_SCOPE_GLOBAL) < 0) throw write_failure(where, "cannot write");
  const ssize_t size = H5Fget_file_image(file_, nullptr, 0);
  if (size < 0) throw write_failure(where, "cannot write");
  std::vector<char> image(static_cast<std::size_t>(size));
  H5Fget_file_image(file_, image.data(), image.size());
  file_.reset();
  committed_ = true;
  return image;
}

std::vector<char> Writer::commit_to_image() {
  if (!in_memory_ || !path_.empty() || committed_)
    throw std::logic_error("commit_to_image: not an open image writer (empty path)");
  return take_image("<image>");
}

void Writer::commit() {
  if (committed_) return;
  if (path_.empty())
    throw std::logic_error("commit: an image writer's bytes go to commit_to_image");
  if (in_memory_) {
    const std::vector<char> image = take_image("<stdout>");
    if (std::fwrite(image.data(), 1, image.size(), stdout) != image.size() ||
        std::fflush(stdout) != 0)
      throw DataError(std::string("<stdout>: write failed: ") + std::strerror(errno));
  } else {
    if (H5Fflush(file_, H5F_SCOPE_GLOBAL) < 0) throw write_failure(path_, "cannot write");
    // A close that fails (its last metadata did not fit) leaves an incomplete file: never renamed.
    const hid_t id = file_.release();
    if (H5Fclose(id) < 0) {
      const DataError err = write_failure(path_, "cannot write");
      std::remove(temp_path_.c_str());
      committed_ = true;
      throw err;
    }
    if (std::rename(temp_path_.c_str(), path_.c_str()) != 0) {
      std::remove(temp_path_.c_str());
      throw DataError(path_ + ": cannot move output into place: " + std::strerror(errno));
    }
  }
  committed_ = true;
}

}  // namespace filmdem::h5
