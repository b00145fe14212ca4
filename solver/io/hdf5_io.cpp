#include "solver/io/hdf5_io.hpp"

#include "solver/io/atomic_file.hpp"

#include <bit>
#include <cstdio>
#include <cstring>
#include <hdf5.h>
#include <stdexcept>
#include <xxhash.h>

namespace rubble {
namespace {

// The checksum is defined over little-endian bytes; hashing memory directly is only right on such machines.
static_assert(std::endian::native == std::endian::little, "hdf5_io checksums assume a little-endian host");

// HDF5 prints its error stack to stderr by default; we turn errors into exceptions with their text instead.
void h5_quiet() {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

// The most specific message on HDF5's error stack (the innermost entry), then clear the stack.
std::string h5_error_text() {
  std::string text;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_DOWNWARD,
      [](unsigned, const H5E_error2_t* e, void* data) -> herr_t {
        if (e->desc && *e->desc) *static_cast<std::string*>(data) = e->desc;
        return 0;
      },
      &text);
  H5Eclear2(H5E_DEFAULT);
  return text.empty() ? "HDF5 error" : text;
}

std::runtime_error h5_error(const std::filesystem::path& path, const std::string& what) {
  return std::runtime_error(path.string() + ": " + what + ": " + h5_error_text());
}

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

H5Id h5_check(hid_t id, herr_t (*closer)(hid_t), const std::filesystem::path& path, const std::string& what) {
  if (id < 0) throw h5_error(path, what);
  return H5Id(id, closer);
}

void h5_check(herr_t rc, const std::filesystem::path& path, const std::string& what) {
  if (rc < 0) throw h5_error(path, what);
}

std::string hash_hex(XXH64_hash_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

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
                const std::filesystem::path& path) {
  const std::string what = "cannot write attribute '" + name + "'";
  H5Id space = h5_check(H5Screate(H5S_SCALAR), H5Sclose, path, what);
  if (const double* d = std::get_if<double>(&value)) {
    H5Id a = h5_check(H5Acreate2(loc, name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                      H5Aclose, path, what);
    h5_check(H5Awrite(a.get(), H5T_NATIVE_DOUBLE, d), path, what);
  } else if (const std::int64_t* i = std::get_if<std::int64_t>(&value)) {
    H5Id a = h5_check(H5Acreate2(loc, name.c_str(), H5T_STD_I64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                      H5Aclose, path, what);
    h5_check(H5Awrite(a.get(), H5T_NATIVE_INT64, i), path, what);
  } else {
    // Fixed-length, NUL-terminated: the simplest string type for every reader (h5dump, h5py).
    const std::string& s = std::get<std::string>(value);
    H5Id type = h5_check(H5Tcopy(H5T_C_S1), H5Tclose, path, what);
    h5_check(H5Tset_size(type.get(), s.size() + 1), path, what);
    h5_check(H5Tset_strpad(type.get(), H5T_STR_NULLTERM), path, what);
    H5Id a = h5_check(H5Acreate2(loc, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                      H5Aclose, path, what);
    h5_check(H5Awrite(a.get(), type.get(), s.c_str()), path, what);
  }
}

void attrs_write(hid_t loc, const H5Attributes& attrs, const std::filesystem::path& path) {
  for (const auto& [name, value] : attrs) attr_write(loc, name, value, path);
}

// Reads a scalar attribute; returns false for types this format does not use (arrays, compounds).
bool attr_read(hid_t attr, H5AttrValue& out, const std::filesystem::path& path, const std::string& name) {
  const std::string what = "cannot read attribute '" + name + "'";
  H5Id space = h5_check(H5Aget_space(attr), H5Sclose, path, what);
  if (H5Sget_simple_extent_npoints(space.get()) != 1) return false;
  H5Id type = h5_check(H5Aget_type(attr), H5Tclose, path, what);
  switch (H5Tget_class(type.get())) {
  case H5T_FLOAT: {
    double d = 0.0;
    h5_check(H5Aread(attr, H5T_NATIVE_DOUBLE, &d), path, what);
    out = d;
    return true;
  }
  case H5T_INTEGER: {
    std::int64_t i = 0;
    h5_check(H5Aread(attr, H5T_NATIVE_INT64, &i), path, what);
    out = i;
    return true;
  }
  case H5T_STRING: {
    if (H5Tis_variable_str(type.get()) > 0) {
      H5Id mem = h5_check(H5Tcopy(H5T_C_S1), H5Tclose, path, what);
      h5_check(H5Tset_size(mem.get(), H5T_VARIABLE), path, what);
      char* s = nullptr;
      h5_check(H5Aread(attr, mem.get(), &s), path, what);
      out = std::string(s ? s : "");
      H5free_memory(s);
      return true;
    }
    const std::size_t size = H5Tget_size(type.get());
    std::string buf(size, '\0');
    H5Id mem = h5_check(H5Tcopy(H5T_C_S1), H5Tclose, path, what);
    h5_check(H5Tset_size(mem.get(), size), path, what);
    h5_check(H5Aread(attr, mem.get(), buf.data()), path, what);
    buf.resize(std::strlen(buf.c_str())); // NUL-terminated or NUL-padded
    out = buf;
    return true;
  }
  default:
    return false;
  }
}

struct AttrsContext {
  H5Attributes* attrs;
  const std::filesystem::path* path;
  std::string error;
};

H5Attributes attrs_read(hid_t loc, const std::filesystem::path& path) {
  H5Attributes attrs;
  AttrsContext ctx{&attrs, &path, {}};
  hsize_t idx = 0;
  const herr_t rc = H5Aiterate2(
      loc, H5_INDEX_NAME, H5_ITER_INC, &idx,
      [](hid_t obj, const char* name, const H5A_info_t*, void* data) -> herr_t {
        auto* c = static_cast<AttrsContext*>(data);
        try {
          H5Id a =
              h5_check(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose, *c->path, std::string("attribute ") + name);
          H5AttrValue v;
          if (attr_read(a.get(), v, *c->path, name)) (*c->attrs)[name] = v;
        } catch (const std::exception& e) {
          c->error = e.what();
          return -1;
        }
        return 0;
      },
      &ctx);
  if (!ctx.error.empty()) throw std::runtime_error(ctx.error);
  h5_check(rc, path, "cannot list attributes");
  return attrs;
}

std::string attr_string(hid_t loc, const char* name, const std::filesystem::path& path) {
  if (H5Aexists(loc, name) <= 0) throw std::runtime_error(path.string() + ": no '" + name + "' attribute");
  H5Id a =
      h5_check(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose, path, std::string("cannot open attribute ") + name);
  H5AttrValue v;
  if (!attr_read(a.get(), v, path, name) || !std::holds_alternative<std::string>(v))
    throw std::runtime_error(path.string() + ": attribute '" + name + "' is not a string");
  return std::get<std::string>(v);
}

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
                   std::size_t elem_bytes, Checksum& sum, const std::filesystem::path& path) {
  const std::string what = "cannot write dataset '" + spec.name + "'";
  hsize_t dims[2] = {rows, cols};
  H5Id space = h5_check(H5Screate_simple(cols ? 2 : 1, dims, nullptr), H5Sclose, path, what);
  H5Id d = h5_check(
      H5Dcreate2(loc, spec.name.c_str(), spec.file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
      H5Dclose, path, what);
  const std::size_t bytes = rows * (cols ? cols : 1) * elem_bytes;
  if (bytes > 0) h5_check(H5Dwrite(d.get(), spec.mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), path, what);
  attr_write(d.get(), "units", std::string(spec.units), path);
  attr_write(d.get(), "description", std::string(spec.description), path);
  sum.add(spec.name, data, bytes);
}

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

std::vector<double> vec3_interleave(const Vec3Array& v) {
  std::vector<double> out(3 * v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    out[3 * i] = v.x[i];
    out[3 * i + 1] = v.y[i];
    out[3 * i + 2] = v.z[i];
  }
  return out;
}

Vec3Array vec3_split(const std::vector<double>& flat) {
  Vec3Array v;
  const std::size_t n = flat.size() / 3;
  v.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    v.x[i] = flat[3 * i];
    v.y[i] = flat[3 * i + 1];
    v.z[i] = flat[3 * i + 2];
  }
  return v;
}

const DatasetSpec kPosition{"position", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, "m", "particle centre"};
const DatasetSpec kVelocity{"velocity", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, "m/s", "particle velocity"};
const DatasetSpec kSpin{"spin", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, "rad/s", "particle angular velocity"};
const DatasetSpec kRadius{"radius", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, "m", "particle radius"};
const DatasetSpec kMass{"mass", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, "kg", "particle mass"};
const DatasetSpec kBody{"body", H5T_STD_I32LE, H5T_NATIVE_INT32, "1", "0 target, 1 projectile"};
const DatasetSpec kOrigin{"origin", H5T_STD_I32LE, H5T_NATIVE_INT32, "1",
                          "index of the particle in its body's pile"};
const DatasetSpec kInLR{"in_LR", H5T_STD_U8LE, H5T_NATIVE_UINT8, "1",
                        "1 if the particle ended in the largest remnant"};

void vec3_write(hid_t loc, const DatasetSpec& spec, const Vec3Array& v, Checksum& sum,
                const std::filesystem::path& path) {
  const std::vector<double> flat = vec3_interleave(v);
  dataset_write(loc, spec, flat.data(), v.size(), 3, sizeof(double), sum, path);
}

Vec3Array vec3_read(hid_t loc, const DatasetSpec& spec, long long rows, Checksum& sum,
                    const std::filesystem::path& path, const std::string& where = "") {
  std::vector<double> flat;
  dataset_read(loc, spec, rows, 3, H5T_FLOAT, flat, sum, path, where);
  return vec3_split(flat);
}

// The per-particle constants: radius, mass, body, origin.
void constants_write(hid_t loc, const Particles& p, Checksum& sum, const std::filesystem::path& path) {
  dataset_write(loc, kRadius, p.radius.data(), p.size(), 0, sizeof(double), sum, path);
  dataset_write(loc, kMass, p.mass.data(), p.size(), 0, sizeof(double), sum, path);
  dataset_write(loc, kBody, p.body.data(), p.size(), 0, sizeof(std::int32_t), sum, path);
  dataset_write(loc, kOrigin, p.origin.data(), p.size(), 0, sizeof(std::int32_t), sum, path);
}

void particles_check_sizes(const Particles& p, const std::filesystem::path& path) {
  const std::size_t n = p.size();
  const bool ok = p.pos.size() == n && p.vel.size() == n && p.spin.size() == n && p.radius.size() == n &&
                  p.body.size() == n && p.origin.size() == n && p.pos.y.size() == n && p.pos.z.size() == n &&
                  p.vel.y.size() == n && p.vel.z.size() == n && p.spin.y.size() == n && p.spin.z.size() == n;
  if (!ok) throw std::invalid_argument(path.string() + ": particle arrays have different lengths");
}

H5Id file_create(const std::filesystem::path& temp, const std::filesystem::path& path) {
  // Format 1.8: object headers with metadata checksums, readable by every current HDF5 tool.
  H5Id fapl = h5_check(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, path, "cannot create file access list");
  h5_check(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_V18), path,
           "cannot set format version");
  return h5_check(H5Fcreate(temp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose, path,
                  "cannot create HDF5 file");
}

// An HDF5 file built in memory (core driver, no backing store): its image is then written by
// file_write_atomic, so a failing disk (full, unwritable) is met by our own write path, never inside HDF5,
// whose half-written open files would otherwise be flushed again at process exit.
H5Id file_create_in_memory(const std::filesystem::path& path) {
  // Earliest format: its superblock carries no open-for-write flags, so the image of the open file is final.
  H5Id fapl = h5_check(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, path, "cannot create file access list");
  h5_check(H5Pset_fapl_core(fapl.get(), 1 << 20, 0), path, "cannot select the in-memory driver");
  return h5_check(H5Fcreate(path.filename().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose, path,
                  "cannot create HDF5 file");
}

std::string file_image(hid_t file, const std::filesystem::path& path) {
  h5_check(H5Fflush(file, H5F_SCOPE_GLOBAL), path, "cannot flush HDF5 file");
  const ssize_t size = H5Fget_file_image(file, nullptr, 0);
  if (size < 0) throw h5_error(path, "cannot get the HDF5 file image");
  std::string image(static_cast<std::size_t>(size), '\0');
  if (H5Fget_file_image(file, image.data(), image.size()) != size)
    throw h5_error(path, "cannot copy the HDF5 file image");
  return image;
}

H5Id file_open(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) throw std::runtime_error(path.string() + ": no such file");
  return h5_check(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, path,
                  "cannot open as HDF5 (truncated or not an HDF5 file)");
}

void checksum_verify(hid_t loc, const Checksum& sum, const std::filesystem::path& path,
                     const std::string& where) {
  const std::string stored = attr_string(loc, "xxh64", path);
  const std::string computed = sum.hex();
  if (stored != computed)
    throw std::runtime_error(path.string() + ": checksum mismatch in " + where + " (stored xxh64 " + stored +
                             ", computed " + computed + "): the file is corrupt");
}

void file_close(H5Id& file, const std::filesystem::path& path) {
  if (file.close() < 0) throw h5_error(path, "cannot close HDF5 file");
}

} // namespace

void particles_write_h5(const std::filesystem::path& path, const Particles& p, const H5Attributes& attrs,
                        const std::vector<std::uint8_t>* in_lr) {
  h5_quiet();
  particles_check_sizes(p, path);
  if (attrs.count("xxh64"))
    throw std::invalid_argument(path.string() + ": attribute name 'xxh64' is reserved");
  if (in_lr && in_lr->size() != p.size())
    throw std::invalid_argument(path.string() + ": in_LR has " + std::to_string(in_lr->size()) +
                                " entries for " + std::to_string(p.size()) + " particles");
  std::string image;
  {
    H5Id file = file_create_in_memory(path);
    Checksum sum;
    vec3_write(file.get(), kPosition, p.pos, sum, path);
    vec3_write(file.get(), kVelocity, p.vel, sum, path);
    vec3_write(file.get(), kSpin, p.spin, sum, path);
    constants_write(file.get(), p, sum, path);
    if (in_lr) dataset_write(file.get(), kInLR, in_lr->data(), p.size(), 0, 1, sum, path);
    attrs_write(file.get(), attrs, path);
    attr_write(file.get(), "xxh64", sum.hex(), path);
    image = file_image(file.get(), path);
    file_close(file, path);
  }
  file_write_atomic(path, image);
}

Particles particles_read_h5(const std::filesystem::path& path, H5Attributes* attrs,
                            std::vector<std::uint8_t>* in_lr) {
  h5_quiet();
  H5Id file = file_open(path);
  Checksum sum;
  Particles p;
  std::vector<double> flat;
  const auto n =
      static_cast<long long>(dataset_read(file.get(), kPosition, -1, 3, H5T_FLOAT, flat, sum, path));
  p.pos = vec3_split(flat);
  p.vel = vec3_read(file.get(), kVelocity, n, sum, path);
  p.spin = vec3_read(file.get(), kSpin, n, sum, path);
  dataset_read(file.get(), kRadius, n, 0, H5T_FLOAT, p.radius, sum, path);
  dataset_read(file.get(), kMass, n, 0, H5T_FLOAT, p.mass, sum, path);
  dataset_read(file.get(), kBody, n, 0, H5T_INTEGER, p.body, sum, path);
  dataset_read(file.get(), kOrigin, n, 0, H5T_INTEGER, p.origin, sum, path);
  std::vector<std::uint8_t> lr;
  if (H5Lexists(file.get(), kInLR.name.c_str(), H5P_DEFAULT) > 0)
    dataset_read(file.get(), kInLR, n, 0, H5T_INTEGER, lr, sum, path);
  checksum_verify(file.get(), sum, path, "the particle datasets");
  if (attrs) {
    *attrs = attrs_read(file.get(), path);
    attrs->erase("xxh64");
  }
  if (in_lr) *in_lr = std::move(lr);
  return p;
}

// ---- snapshots --------------------------------------------------------------------------------------

namespace {
std::string snapshot_group_name(std::size_t index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "snapshot_%06zu", index);
  return buf;
}
} // namespace

struct SnapshotWriter::Impl {
  std::filesystem::path path;
  AtomicPath atomic;
  H5Id file;
  std::size_t count = 0;
  std::size_t n = 0;
  bool closed = false;

  explicit Impl(const std::filesystem::path& p) : path(p), atomic(p) {}
};

SnapshotWriter::SnapshotWriter(const std::filesystem::path& path, const H5Attributes& attrs)
    : impl_(std::make_unique<Impl>(path)) {
  h5_quiet();
  if (attrs.count("xxh64") || attrs.count("count"))
    throw std::invalid_argument(path.string() + ": attribute names 'xxh64' and 'count' are reserved");
  impl_->file = file_create(impl_->atomic.temp(), path);
  attrs_write(impl_->file.get(), attrs, path);
}

// Without close() the run did not finish: the temporary file goes (AtomicPath's destructor).
SnapshotWriter::~SnapshotWriter() = default;

void SnapshotWriter::append(std::int64_t step, double time_s, const Particles& p) {
  h5_quiet();
  Impl& s = *impl_;
  if (s.closed) throw std::logic_error(s.path.string() + ": append after close");
  particles_check_sizes(p, s.path);
  if (s.count == 0) {
    s.n = p.size();
    Checksum sum;
    constants_write(s.file.get(), p, sum, s.path);
    attr_write(s.file.get(), "xxh64", sum.hex(), s.path);
  } else if (p.size() != s.n) {
    throw std::invalid_argument(s.path.string() + ": snapshot has " + std::to_string(p.size()) +
                                " particles, the first had " + std::to_string(s.n));
  }
  const std::string name = snapshot_group_name(s.count + 1);
  H5Id g = h5_check(H5Gcreate2(s.file.get(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose,
                    s.path, "cannot create group " + name);
  Checksum sum;
  vec3_write(g.get(), kPosition, p.pos, sum, s.path);
  vec3_write(g.get(), kVelocity, p.vel, sum, s.path);
  vec3_write(g.get(), kSpin, p.spin, sum, s.path);
  attr_write(g.get(), "step", step, s.path);
  attr_write(g.get(), "time_s", time_s, s.path);
  attr_write(g.get(), "xxh64", sum.hex(), s.path);
  ++s.count;
}

void SnapshotWriter::close() {
  h5_quiet();
  Impl& s = *impl_;
  if (s.closed) return;
  attr_write(s.file.get(), "count", static_cast<std::int64_t>(s.count), s.path);
  file_close(s.file, s.path);
  s.closed = true;
  s.atomic.commit();
}

std::size_t SnapshotWriter::count() const {
  return impl_->count;
}

std::size_t snapshots_count_h5(const std::filesystem::path& path) {
  h5_quiet();
  H5Id file = file_open(path);
  const auto c = attr_number<std::int64_t>(file.get(), "count", path, "the file");
  if (c < 0) throw std::runtime_error(path.string() + ": negative snapshot count");
  return static_cast<std::size_t>(c);
}

Snapshot snapshot_read_h5(const std::filesystem::path& path, std::size_t index) {
  h5_quiet();
  H5Id file = file_open(path);
  const std::string name = snapshot_group_name(index);
  if (H5Lexists(file.get(), name.c_str(), H5P_DEFAULT) <= 0)
    throw std::runtime_error(path.string() + ": no group '/" + name + "'");
  H5Id g =
      h5_check(H5Gopen2(file.get(), name.c_str(), H5P_DEFAULT), H5Gclose, path, "cannot open group " + name);
  Snapshot snap;
  Checksum sum;
  const std::string where = "/" + name;
  std::vector<double> flat;
  const auto n =
      static_cast<long long>(dataset_read(g.get(), kPosition, -1, 3, H5T_FLOAT, flat, sum, path, where));
  snap.pos = vec3_split(flat);
  snap.vel = vec3_read(g.get(), kVelocity, n, sum, path, where);
  snap.spin = vec3_read(g.get(), kSpin, n, sum, path, where);
  checksum_verify(g.get(), sum, path, where);
  snap.step = attr_number<std::int64_t>(g.get(), "step", path, where);
  snap.time_s = attr_number<double>(g.get(), "time_s", path, where);
  return snap;
}

} // namespace rubble
