#include "solver/io/xdmf.hpp"

#include "solver/io/atomic_file.hpp"

#include <fmt/format.h>

namespace rubble {
namespace {

// Units travel in the field names (the project's column convention: velocity_mps, mass_kg), because
// meshio rejects <Information> children inside an Attribute.
struct Field {
  const char* dataset;
  const char* name;
  const char* type; // Scalar | Vector
  const char* number_type;
  int precision;
};
const Field kMoving[] = {
    {"velocity", "velocity_mps", "Vector", "Float", 8},
    {"spin", "spin_radps", "Vector", "Float", 8},
};
const Field kConstant[] = {
    {"radius", "radius_m", "Scalar", "Float", 8},
    {"mass", "mass_kg", "Scalar", "Float", 8},
    {"body", "body", "Scalar", "Int", 4}, // 0 target, 1 projectile
    {"origin", "origin", "Scalar", "Int", 4},
};
const Field kInLR{"in_LR", "in_LR", "Scalar", "UInt", 1};
// Each particle's fragment (0 the largest remnant, 1 the second, then by mass; docs/outcome.md): final.h5's
// at the end, each frame's own in a series.
const Field kFragment{"fragment", "fragment", "Scalar", "Int", 4};

std::string data_item(const std::string& h5_name, const std::string& dataset, std::size_t n, bool vector,
                      const char* number_type, int precision, const char* indent) {
  return fmt::format("{}<DataItem Dimensions=\"{}{}\" NumberType=\"{}\" Precision=\"{}\" Format=\"HDF\">"
                     "{}:/{}</DataItem>\n",
                     indent, n, vector ? " 3" : "", number_type, precision, h5_name, dataset);
}

std::string attribute(const std::string& h5_name, const std::string& prefix, const Field& f, std::size_t n,
                      const char* indent) {
  const bool vector = std::string(f.type) == "Vector";
  return fmt::format("{}<Attribute Name=\"{}\" AttributeType=\"{}\" Center=\"Node\">\n", indent, f.name,
                     f.type) +
         data_item(h5_name, prefix + f.dataset, n, vector, f.number_type, f.precision,
                   (std::string(indent) + "  ").c_str()) +
         fmt::format("{}</Attribute>\n", indent);
}

// Polyvertex needs a connectivity list for meshio; 0..n-1 inline (6 bytes a particle of XML).
std::string topology(std::size_t n, const char* indent) {
  std::string ids;
  ids.reserve(n * 7);
  for (std::size_t i = 0; i < n; ++i) {
    if (i) ids += ' ';
    ids += std::to_string(i);
  }
  return fmt::format(
      "{0}<Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{1}\" NodesPerElement=\"1\">\n"
      "{0}  <DataItem Dimensions=\"{1} 1\" NumberType=\"Int\" Precision=\"8\" Format=\"XML\">{2}"
      "</DataItem>\n{0}</Topology>\n",
      indent, n, ids);
}

std::string grid_body(const std::string& h5_name, const std::string& prefix, std::size_t n,
                      const char* indent, const std::string& topo) {
  std::string s = topo;
  s += fmt::format("{}<Geometry GeometryType=\"XYZ\">\n", indent);
  s += data_item(h5_name, prefix + "position", n, true, "Float", 8, (std::string(indent) + "  ").c_str());
  s += fmt::format("{}</Geometry>\n", indent);
  // Positions again as a field: meshio's time-series reader takes the geometry of the first frame only.
  s += attribute(h5_name, prefix, {"position", "position_m", "Vector", "Float", 8}, n, indent);
  for (const auto& f : kMoving) s += attribute(h5_name, prefix, f, n, indent);
  for (const auto& f : kConstant) s += attribute(h5_name, "", f, n, indent);
  return s;
}

const char* const kHeader =
    "<?xml version=\"1.0\" ?>\n"
    "<!-- rubble particles (docs/result.md). Units: position m, velocity m/s, spin "
    "rad/s, radius m, mass kg, time s; body 0 target, 1 projectile -->\n"
    "<Xdmf Version=\"3.0\" xmlns:xi=\"http://www.w3.org/2001/XInclude\">\n  <Domain>\n";
const char* const kFooter = "  </Domain>\n</Xdmf>\n";

} // namespace

std::string xdmf_particles_text(const std::string& h5_name, std::size_t n, bool has_in_lr,
                                bool has_fragment) {
  std::string s = kHeader;
  s += "    <Grid Name=\"particles\" GridType=\"Uniform\">\n";
  s += grid_body(h5_name, "", n, "      ", topology(n, "      "));
  if (has_in_lr) s += attribute(h5_name, "", kInLR, n, "      ");
  if (has_fragment) s += attribute(h5_name, "", kFragment, n, "      ");
  s += "    </Grid>\n";
  return s + kFooter;
}

std::string xdmf_snapshots_text(const std::string& h5_name, std::size_t n,
                                const std::vector<XdmfFrame>& frames, bool has_fragment) {
  std::string s = kHeader;
  s += "    <Grid Name=\"snapshots\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const std::string group = fmt::format("snapshot_{:06d}/", k + 1);
    s += fmt::format("      <Grid Name=\"step_{}\" GridType=\"Uniform\">\n", frames[k].step);
    s += fmt::format("        <Time Value=\"{:.17g}\"/>\n", frames[k].time_s);
    // The connectivity is written once and included, so the file stays small for many frames.
    const std::string topo =
        k == 0
            ? topology(n, "        ")
            : fmt::format(
                  "        <xi:include xpointer=\"xpointer(//Grid[@Name=&quot;step_{}&quot;]/Topology)\"/>\n",
                  frames[0].step);
    s += grid_body(h5_name, group, n, "        ", topo);
    if (has_fragment) s += attribute(h5_name, group, kFragment, n, "        ");
    s += "      </Grid>\n";
  }
  s += "    </Grid>\n";
  return s + kFooter;
}

void xdmf_particles_write(const std::filesystem::path& h5, std::size_t n, bool has_in_lr, bool has_fragment) {
  auto path = h5;
  file_write_atomic(path.replace_extension(".xdmf"),
                    xdmf_particles_text(h5.filename().string(), n, has_in_lr, has_fragment));
}

void xdmf_snapshots_write(const std::filesystem::path& h5, std::size_t n,
                          const std::vector<XdmfFrame>& frames, bool has_fragment) {
  auto path = h5;
  file_write_atomic(path.replace_extension(".xdmf"),
                    xdmf_snapshots_text(h5.filename().string(), n, frames, has_fragment));
}

} // namespace rubble
