// The particle file (one state per file: piles, final states); its layout is in hdf5_io.hpp.
#include "solver/io/hdf5_io.hpp"

#include "solver/io/atomic_file.hpp"
#include "solver/io/hdf5_layer.hpp"

#include <stdexcept>

namespace rubble {
namespace h5 {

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

void vec3_write(hid_t loc, const DatasetSpec& spec, const Vec3Array& v, Checksum& sum,
                const std::filesystem::path& path) {
  const std::vector<double> flat = vec3_interleave(v);
  dataset_write(loc, spec, flat.data(), v.size(), 3, sizeof(double), sum, path);
}

Vec3Array vec3_read(hid_t loc, const DatasetSpec& spec, long long rows, Checksum& sum,
                    const std::filesystem::path& path, const std::string& where) {
  std::vector<double> flat;
  dataset_read(loc, spec, rows, 3, H5T_FLOAT, flat, sum, path, where);
  return vec3_split(flat);
}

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

} // namespace h5

using namespace h5;

void particles_write_h5(const std::filesystem::path& path, const Particles& p, const H5Attributes& attrs,
                        const std::vector<std::uint8_t>* in_lr, const std::vector<std::int32_t>* fragment) {
  h5_quiet();
  particles_check_sizes(p, path);
  if (attrs.count("xxh64"))
    throw std::invalid_argument(path.string() + ": attribute name 'xxh64' is reserved");
  if (in_lr && in_lr->size() != p.size())
    throw std::invalid_argument(path.string() + ": in_LR has " + std::to_string(in_lr->size()) +
                                " entries for " + std::to_string(p.size()) + " particles");
  if (fragment && fragment->size() != p.size())
    throw std::invalid_argument(path.string() + ": fragment has " + std::to_string(fragment->size()) +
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
    if (fragment)
      dataset_write(file.get(), kFragment, fragment->data(), p.size(), 0, sizeof(std::int32_t), sum, path);
    attrs_write(file.get(), attrs, path);
    attr_write(file.get(), "xxh64", sum.hex(), path);
    image = file_image(file.get(), path);
    file_close(file, path);
  }
  file_write_atomic(path, image);
}

Particles particles_read_h5(const std::filesystem::path& path, H5Attributes* attrs,
                            std::vector<std::uint8_t>* in_lr, std::vector<std::int32_t>* fragment) {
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
  std::vector<std::int32_t> frag;
  if (H5Lexists(file.get(), kFragment.name.c_str(), H5P_DEFAULT) > 0)
    dataset_read(file.get(), kFragment, n, 0, H5T_INTEGER, frag, sum, path);
  checksum_verify(file.get(), sum, path, "the particle datasets");
  if (attrs) {
    *attrs = attrs_read(file.get(), path);
    attrs->erase("xxh64");
  }
  if (in_lr) *in_lr = std::move(lr);
  if (fragment) *fragment = std::move(frag);
  return p;
}

} // namespace rubble
