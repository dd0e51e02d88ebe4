#include "model/materials.h"

namespace drape::detail {

namespace {

// Order-of-magnitude presets for the mass-spring model. Densities are typical fabric weights;
// the moduli are kept soft enough for the explicit integrators at the shipped substeps.
// A measured material library (with its sources) belongs to the fabric work, not here.
const MaterialSettings kMaterials[] = {
    // name       density  stretch  shear  bend  damping  drag
    {"default", 0.20, 500.0, 50.0, 5.0, 0.005, 0.05},
    {"cotton", 0.15, 800.0, 60.0, 6.0, 0.008, 0.05},
    {"silk", 0.06, 300.0, 20.0, 1.0, 0.003, 0.05},
    {"denim", 0.40, 2000.0, 200.0, 40.0, 0.02, 0.05},
};

}  // namespace

const MaterialSettings* find_material(const std::string& name) {
  for (const MaterialSettings& m : kMaterials)
    if (m.name == name) return &m;
  return nullptr;
}

std::vector<std::string> material_names() {
  std::vector<std::string> names;
  for (const MaterialSettings& m : kMaterials) names.push_back(m.name);
  return names;
}

}  // namespace drape::detail
