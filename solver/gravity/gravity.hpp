// Newtonian self-gravity, softened over the particle radius (METHOD 3).
//
// Softening: the Monaghan/Hernquist-Katz cubic-spline kernel with length h. Beyond r >= h the force is
// exactly Newtonian, so with h = 2 r_particle two touching (or separated) spheres attract exactly as point
// masses; only overlapping spheres feel a softened, finite force.
#pragma once

#include "solver/core/particles.hpp"
#include "solver/core/physics.hpp"
#include "solver/gravity/gravity_simd.hpp"

#include <cstdint>
#include <span>
#include <utility>
#include <vector>

namespace rubble::gravity {

enum class Method { Direct, Tree };

struct Options {
  Method method = Method::Tree;
  double theta = 0.5;     // Barnes-Hut opening angle
  double softening = 0.0; // spline softening length h, m (force Newtonian beyond h)
  int leaf_size = 16;     // max particles per tree leaf
  bool quadrupole = true; // monopole + quadrupole (false: monopole only)
  int group_size = 128;   // tree walk: particles sharing one interaction list (largest cells up to this size)
};

inline constexpr double G = physics::G; // m^3 kg^-1 s^-2 (solver/core/physics.hpp)

// Accelerations (overwritten into acc, resized to N) and the total potential energy (J, each pair once).
double compute(const Vec3Array& pos, std::span<const double> mass, const Options& opt, Vec3Array& acc);

// Direct O(N^2) summation in mixed precision (gravity_simd.hpp: ~1e-6 relative force error). Same contract
// as compute().
double direct_compute(const Vec3Array& pos, std::span<const double> mass, double softening, Vec3Array& acc);
// Direct summation in double throughout: the reference the fast kernels are tested against.
double direct_compute_reference(const Vec3Array& pos, std::span<const double> mass, double softening,
                                Vec3Array& acc);

// Barnes-Hut octree with monopole + traceless quadrupole about each cell's centre of mass. A Tree object is
// kept between calls so its storage is reused; the solver rebuilds it at each gravity evaluation (build ~5%
// of build + walk at N = 11000), and gravity::compute builds a new one per call.
// Deterministic: each particle's sum is accumulated by one thread in a fixed order, so the output is
// bit-identical for the same input whatever the thread count.
class Tree {
public:
  // Sort particles by Morton key, build the octree and its multipoles. Copies pos and mass. theta and
  // softening are baked into the opening radii here: walk() uses the options given to the last build().
  void build(const Vec3Array& pos, std::span<const double> mass, const Options& opt);
  // Accelerations at the particles the tree was built from (original order) and the potential energy
  // 0.5 sum m_i phi_i (J). Keeps (8 N + 10 nodes) doubles of scratch per OpenMP thread between calls.
  double walk(Vec3Array& acc);

  struct Node {
    double centre[3]; // geometric centre of the cube
    double com[3];    // centre of mass
    double mass;
    double quad[6];          // traceless quadrupole about com: xx, xy, xz, yy, yz, zz
    double bmax;             // upper bound of the distance of the cell's particles from com
    double open_radius;      // accept the cell from a point farther than this from com
    std::int32_t begin, end; // particle range in tree order
    std::int32_t skip;       // next node in depth-first order when the subtree is not entered
    bool leaf;
  };
  // Interactions evaluated by the last walk (summed over particles): near-field pairs and far-field cells.
  struct WalkStats {
    std::int64_t particle_interactions = 0, cell_interactions = 0;
    std::int64_t spline_candidates = 0; // particle pairs in the list that may be closer than h
  };
  WalkStats walk_stats() const { return stats_; }
  std::span<const Node> nodes() const { return nodes_; }
  std::span<const std::int32_t> order() const { return order_; } // tree position -> original index
  // Particle ranges [begin, end) in tree order that the walk takes as one group each.
  std::span<const std::pair<std::int32_t, std::int32_t>> groups() const { return groups_; }

private:
  Options opt_{};
  WalkStats stats_{};
  std::vector<Node> nodes_;
  std::vector<std::int32_t> order_;
  std::vector<double> x_, y_, z_, m_;      // particles in tree order
  std::vector<double> ax_, ay_, az_, phi_; // results in tree order
  std::vector<std::uint64_t> keys_;        // Morton keys in tree order
  std::vector<std::pair<std::uint64_t, std::int32_t>>
      sorted_;                                                // (key, index), kept: the next sort starts here
  std::vector<std::pair<std::int32_t, std::int32_t>> groups_; // particle ranges walked as one group
  std::vector<simd::ChildBlock> blocks_; // per internal node its children, plus one holding the root
  std::int32_t root_block_ = 0;
  std::vector<float> cell_mq_; // per node: mass, quadrupole (6), padding, in float for the lists
  std::vector<float> mf_;      // particle masses in tree order, float
  std::vector<std::vector<std::int32_t>> walk_scratch_; // per-thread cells, leaves and stack of the walk
  std::vector<std::vector<float>> scratch_; // per-thread interaction-list storage, reused between walks
  void blocks_build();
  std::int32_t node_build(std::int32_t begin, std::int32_t end, int level, const double centre[3],
                          double size);
};

} // namespace rubble::gravity
