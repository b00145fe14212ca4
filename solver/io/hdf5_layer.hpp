// The HDF5 layer under solver/io/hdf5_io.hpp (internal to hdf5_layer.cpp, hdf5_io.cpp, hdf5_snapshots.cpp):
// RAII identifiers, errors as exceptions, attributes, contiguous datasets with the running checksum, files
// built in memory; then the particle datasets that the particle file and the snapshot file share.
#pragma once

#include "solver/core/particles.hpp"
#include "solver/io/hdf5_io.hpp"

#include <bit>
#include <cstdint>
#include <filesystem>
#include <hdf5.h>
#include <stdexcept>
#include <string>
#include <vector>
#include <xxhash.h>

namespace rubble::h5 {

// The checksum is defined over little-endian bytes; hashing memory directly is only right on such machines.
static_assert(std::endian::native == std::endian::little, "hdf5_io checksums assume a little-endian host");

// HDF5 prints its error stack to stderr by default; we turn errors into exceptions with their text instead.
void h5_quiet();
// The most specific message on HDF5's error stack (the innermost entry), then clear the stack.
std::string h5_error_text();
// Throws for a failed HDF5 call: OutputFull (atomic_file.hpp) when the system's reason is a full disk, quota
// or file size limit, else std::runtime_error; both name the path, what failed and HDF5's reason.
[[noreturn]] void h5_fail(const std::filesystem::path& path, const std::string& what);

// Owns one HDF5 identifier.
class H5Id {
public:
  H5Id() = default;
  H5Id(hid_t id, herr_t (*closer)(hid_t)) : id_(id), closer_(closer) {}
  H5Id(H5Id&& o) noexcept : id_(o.id_), closer_(o.closer_) { o.id_ = -1; }
  H5Id& operator=(H5Id&& o) noexcept {
    std::swap(id_, o.id_);
    std::swap(closer_, o.closer_);
    return *this;
  }
  H5Id(const H5Id&) = delete;
  H5Id& operator=(const H5Id&) = delete;
  ~H5Id() { close(); }
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  herr_t close() {
    herr_t rc = 0;
    if (id_ >= 0) rc = closer_(id_);
    id_ = -1;
    return rc;
  }

private:
  hid_t id_ = -1;
  herr_t (*closer_)(hid_t) = nullptr;
};

H5Id h5_check(hid_t id, herr_t (*closer)(hid_t), const std::filesystem::path& path, const std::string& what);
void h5_check(herr_t rc, const std::filesystem::path& path, const std::string& what);

std::string hash_hex(XXH64_hash_t h);

// Incremental checksum over (name, bytes) of each dataset.
class Checksum {
public:
  Checksum() : state_(XXH64_createState()) {
    if (!state_) throw std::bad_alloc();
    XXH64_reset(state_, 0);
  }
  ~Checksum() { XXH64_freeState(state_); }
  Checksum(const Checksum&) = delete;
  Checksum& operator=(const Checksum&) = delete;
  void add(const std::string& name, const void* data, std::size_t bytes) {
    XXH64_update(state_, name.c_str(), name.size() + 1);
    if (bytes > 0) XXH64_update(state_, data, bytes);
  }
  std::string hex() const { return hash_hex(XXH64_digest(state_)); }

private:
  XXH64_state_t* state_;
};

// ---- attributes -------------------------------------------------------------------------------------

void attr_write(hid_t loc, const std::string& name, const H5AttrValue& value,
                const std::filesystem::path& path);
void attrs_write(hid_t loc, const H5Attributes& attrs, const std::filesystem::path& path);
// Reads a scalar attribute; returns false for types this format does not use (arrays, compounds).
bool attr_read(hid_t attr, H5AttrValue& out, const std::filesystem::path& path, const std::string& name);
H5Attributes attrs_read(hid_t loc, const std::filesystem::path& path);
std::string attr_string(hid_t loc, const char* name, const std::filesystem::path& path);

template <class T>
T attr_number(hid_t loc, const char* name, const std::filesystem::path& path, const std::string& where) {
  if (H5Aexists(loc, name) <= 0)
    throw std::runtime_error(path.string() + ": " + where + " has no '" + name + "' attribute");
  H5Id a =
      h5_check(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose, path, std::string("cannot open attribute ") + name);
  H5AttrValue v;
  if (!attr_read(a.get(), v, path, name) || std::holds_alternative<std::string>(v))
    throw std::runtime_error(path.string() + ": attribute '" + name + "' of " + where + " is not a number");
  if (const double* d = std::get_if<double>(&v)) return static_cast<T>(*d);
  return static_cast<T>(std::get<std::int64_t>(v));
}

// ---- datasets ---------------------------------------------------------------------------------------

struct DatasetSpec {
  std::string name; // relative to the location
  hid_t file_type;
  hid_t mem_type;
  const char* units;
  const char* description;
};

// Writes a 1-D (cols = 0) or N x cols dataset, contiguous (so its bytes can be located and are exactly the
// hashed bytes), with units and description attributes.
void dataset_write(hid_t loc, const DatasetSpec& spec, const void* data, std::size_t rows, std::size_t cols,
                   std::size_t elem_bytes, Checksum& sum, const std::filesystem::path& path);

// Reads a dataset that must have `rows` (or any rows, if rows < 0) by cols (0: 1-D) elements of the given
// type class. Returns the row count.
template <class T>
std::size_t dataset_read(hid_t loc, const DatasetSpec& spec, long long rows, std::size_t cols,
                         H5T_class_t cls, std::vector<T>& out, Checksum& sum,
                         const std::filesystem::path& path, const std::string& where = "") {
  const std::string full = where + "/" + spec.name;
  if (H5Lexists(loc, spec.name.c_str(), H5P_DEFAULT) <= 0)
    throw std::runtime_error(path.string() + ": missing dataset '" + full + "'");
  const std::string what = "cannot read dataset '" + full + "'";
  H5Id d = h5_check(H5Dopen2(loc, spec.name.c_str(), H5P_DEFAULT), H5Dclose, path, what);
  H5Id type = h5_check(H5Dget_type(d.get()), H5Tclose, path, what);
  if (H5Tget_class(type.get()) != cls)
    throw std::runtime_error(path.string() + ": dataset '" + full + "' has the wrong type (expected " +
                             (cls == H5T_FLOAT ? "floating point" : "integer") + ")");
  H5Id space = h5_check(H5Dget_space(d.get()), H5Sclose, path, what);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  hsize_t dims[H5S_MAX_RANK] = {};
  if (rank > 0) H5Sget_simple_extent_dims(space.get(), dims, nullptr);
  const int want_rank = cols ? 2 : 1;
  const bool rows_ok = rows < 0 || (rank >= 1 && dims[0] == static_cast<hsize_t>(rows));
  if (rank != want_rank || !rows_ok || (cols && dims[1] != cols)) {
    std::string got = "(";
    for (int r = 0; r < rank; ++r) got += (r ? ", " : "") + std::to_string(dims[r]);
    got += ")";
    const std::string want_rows = rows < 0 ? "N" : std::to_string(rows);
    const std::string want = "(" + want_rows + (cols ? ", " + std::to_string(cols) : "") + ")";
    throw std::runtime_error(path.string() + ": dataset '" + full + "' has shape " + got + ", expected " +
                             want);
  }
  const std::size_t n = dims[0];
  out.assign(n * (cols ? cols : 1), T{});
  if (!out.empty())
    h5_check(H5Dread(d.get(), spec.mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()), path, what);
  sum.add(spec.name, out.data(), out.size() * sizeof(T));
  return n;
}

// ---- files ------------------------------------------------------------------------------------------

H5Id file_create(const std::filesystem::path& temp, const std::filesystem::path& path);
// An HDF5 file built in memory (core driver, no backing store): its image is then written by
// file_write_atomic, so a failing disk (full, unwritable) is met by our own write path, never inside HDF5,
// whose half-written open files would otherwise be flushed again at process exit.
H5Id file_create_in_memory(const std::filesystem::path& path);
std::string file_image(hid_t file, const std::filesystem::path& path);
H5Id file_open(const std::filesystem::path& path);
void checksum_verify(hid_t loc, const Checksum& sum, const std::filesystem::path& path,
                     const std::string& where);
void file_close(H5Id& file, const std::filesystem::path& path);

// ---- the particle datasets (hdf5_io.cpp), shared by the particle file and the snapshot file -----------

inline const DatasetSpec kPosition{"position", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, "m", "particle centre"};
inline const DatasetSpec kVelocity{"velocity", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, "m/s", "particle velocity"};
inline const DatasetSpec kSpin{"spin", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, "rad/s",
                               "particle angular velocity"};
inline const DatasetSpec kRadius{"radius", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, "m", "particle radius"};
inline const DatasetSpec kMass{"mass", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, "kg", "particle mass"};
inline const DatasetSpec kBody{"body", H5T_STD_I32LE, H5T_NATIVE_INT32, "1", "0 target, 1 projectile"};
inline const DatasetSpec kOrigin{"origin", H5T_STD_I32LE, H5T_NATIVE_INT32, "1",
                                 "index of the particle in its body's pile"};
inline const DatasetSpec kInLR{"in_LR", H5T_STD_U8LE, H5T_NATIVE_UINT8, "1",
                               "1 if the particle ended in the largest remnant"};
inline const DatasetSpec kFragment{
    "fragment", H5T_STD_I32LE, H5T_NATIVE_INT32, "1",
    "the particle's fragment: 0 the largest remnant, 1 the second, then by mass"};

std::vector<double> vec3_interleave(const Vec3Array& v);
Vec3Array vec3_split(const std::vector<double>& flat);
void vec3_write(hid_t loc, const DatasetSpec& spec, const Vec3Array& v, Checksum& sum,
                const std::filesystem::path& path);
Vec3Array vec3_read(hid_t loc, const DatasetSpec& spec, long long rows, Checksum& sum,
                    const std::filesystem::path& path, const std::string& where = "");
// The per-particle constants: radius, mass, body, origin.
void constants_write(hid_t loc, const Particles& p, Checksum& sum, const std::filesystem::path& path);
void particles_check_sizes(const Particles& p, const std::filesystem::path& path);

} // namespace rubble::h5
