// The model: the baked, immutable topology and rest state of a cloth. Built once from Settings;
// the state (state.h) holds what changes. Springs are one array per field (structure of arrays).
#pragma once

#include <drape/settings.h>

#include <cstdint>
#include <vector>

namespace drape {

enum class SpringKind : std::uint8_t { kStructural = 0, kShear = 1, kBending = 2 };

struct Springs {
  std::vector<std::int32_t> a, b;  // particle indices
  std::vector<double> rest;        // m, rest length
  std::vector<double> stiffness;   // N/m, Hooke constant k
  std::vector<double> damping;     // N*s/m, along the spring
  std::vector<SpringKind> kind;
  std::size_t size() const { return a.size(); }
};

struct Model {
  std::size_t particle_count = 0;
  std::vector<double> rest_x, rest_y, rest_z;  // m, initial positions
  std::vector<double> mass;                    // kg, lumped from the areal density
  std::vector<double> area;                    // m^2, lumped area (for drag)
  std::vector<double> u, v;                    // texture coordinates in [0,1]
  std::vector<std::int32_t> triangles;         // 3 indices per triangle, counter-clockwise
  std::vector<std::int32_t> triangle_springs;  // 3 per triangle: spring along each edge, or -1
  Springs springs;
  int grid_nu = 0, grid_nv = 0;      // grid size, 0 for a mesh cloth
  double total_mass = 0.0;           // kg
  std::vector<std::int32_t> pinned;  // particles held fixed, sorted, unique

  struct Motion {
    std::vector<std::int32_t> particles;
    Vec3 velocity;      // m/s
    double start, end;  // s
  };
  std::vector<Motion> motions;
};

// Builds the model; throws Error(kInput) for a bad selector or mesh.
Model build_model(const Settings& settings);

// Resolves one selector ("corner:top-left", "row:0", "col:3", "index:17", "all") to particles.
std::vector<std::int32_t> select_particles(const Model& model, const std::string& selector,
                                           const std::string& where);

}  // namespace drape
