#include "solver/io/hdf5_layer.hpp"

#include "solver/io/atomic_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace rubble::h5 {

void h5_quiet() {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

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

void h5_fail(const std::filesystem::path& path, const std::string& what) {
  const int err = errno; // the failed write's, before the error stack is walked
  const std::string reason = h5_error_text();
  // A full disk: the system's reason alone (HDF5's text for it is a multi-line dump of the write call).
  if (errno_means_full(err))
    throw OutputFull(path.string() + ": " + what + ": " + std::strerror(err) + output_full_advice(err));
  throw std::runtime_error(path.string() + ": " + what + ": " + reason);
}

H5Id h5_check(hid_t id, herr_t (*closer)(hid_t), const std::filesystem::path& path, const std::string& what) {
  if (id < 0) h5_fail(path, what);
  return H5Id(id, closer);
}

void h5_check(herr_t rc, const std::filesystem::path& path, const std::string& what) {
  if (rc < 0) h5_fail(path, what);
}

std::string hash_hex(XXH64_hash_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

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

H5Id file_create(const std::filesystem::path& temp, const std::filesystem::path& path) {
  // Format 1.8: object headers with metadata checksums, readable by every current HDF5 tool.
  H5Id fapl = h5_check(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, path, "cannot create file access list");
  h5_check(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_V18), path,
           "cannot set format version");
  return h5_check(H5Fcreate(temp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose, path,
                  "cannot create HDF5 file");
}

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
  if (size < 0) h5_fail(path, "cannot get the HDF5 file image");
  std::string image(static_cast<std::size_t>(size), '\0');
  if (H5Fget_file_image(file, image.data(), image.size()) != size)
    h5_fail(path, "cannot copy the HDF5 file image");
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
  if (file.close() < 0) h5_fail(path, "cannot close HDF5 file");
}

} // namespace rubble::h5
