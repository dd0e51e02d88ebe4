// `drape info`: a scene's model as the simulation builds it (particles, springs, bending,
// mass, dt, frames, pins), its colliders, contact, tearing and cuts.
#include "info_command.h"

#include "command.h"

#include <drape/drape.h>

#include <fmt/format.h>
#include <memory>
#include <string>
#include <vector>

namespace drape::cli {

namespace {

std::string vec3_text(const Vec3& v) {
  return fmt::format("({:.4g}, {:.4g}, {:.4g})", v.x(), v.y(), v.z());
}

void print_collider(const ColliderSettings& c) {
  const std::string shape = collider_summary(c);
  std::string motion;
  if (!c.motion.keyframes.empty())
    motion = fmt::format(", {} keyframes", c.motion.keyframes.size());
  else if (c.motion.moves())
    motion =
        fmt::format(", moving {} m/s, turning {} rad/s from {} s", vec3_text(c.motion.velocity),
                    vec3_text(c.motion.angular_velocity), c.motion.start);
  fmt::print("collider:    {}, friction {} (static {}), thickness {} m{}\n", shape, c.friction,
             c.static_friction, c.thickness, motion);
}

// Contact, tearing and scripted cuts.
void print_contact(const Settings& s) {
  fmt::print(
      "contact:     swept test {}; self-collision {}\n", s.collision.continuous ? "on" : "off",
      s.collision.self
          ? fmt::format("on, thickness {} m, friction {} (static {})", s.collision.self_thickness,
                        s.collision.self_friction, s.collision.self_static_friction)
          : std::string("off"));
  if (s.tearing.enabled && s.tearing.model == TearingModel::kThreshold)
    fmt::print("tearing:     threshold, max_force {} N, max_strain {}\n", s.tearing.max_force,
               s.tearing.max_strain);
  else if (s.tearing.enabled)
    fmt::print(
        "tearing:     progressive, strength {} / {} N/m (warp / weft), crack speed {} m/s, "
        "at most {} edge{} per step\n",
        s.tearing.strength_warp, s.tearing.strength_weft, s.tearing.crack_speed,
        s.tearing.max_per_step, s.tearing.max_per_step == 1 ? "" : "s");
  for (const CutSettings& c : s.cuts)
    fmt::print("cut:         at {} s from ({}, {}, {}) to ({}, {}, {})\n", c.time, c.from.x(),
               c.from.y(), c.from.z(), c.to.x(), c.to.y(), c.to.z());
}

struct InfoOptions {
  std::string scene;
  std::vector<std::string> sets;
};

int info(const InfoOptions& o) {
  const Settings s = load_scene(o.scene, parse_overrides(o.sets));
  const Simulation sim(s);
  const Model& m = sim.model();
  std::size_t by_kind[3] = {0, 0, 0};
  for (SpringKind k : m.springs.kind) ++by_kind[int(k)];
  fmt::print("scene:       {} ({})\n", s.name, s.source);
  if (!s.description.empty()) fmt::print("             {}\n", s.description);
  if (s.cloth.is_grid())
    fmt::print("cloth:       grid {} x {}, {} x {} m{}\n", s.cloth.nu, s.cloth.nv, s.cloth.width,
               s.cloth.height, s.cloth.shape == ClothShape::kDisk ? ", disk" : "");
  else
    fmt::print("cloth:       mesh {}\n", s.cloth.mesh);
  fmt::print("particles:   {}\n", m.particle_count);
  fmt::print("springs:     {} ({} structural, {} shear, {} bending)\n", m.springs.size(),
             by_kind[0], by_kind[1], by_kind[2]);
  const MaterialSettings& fabric = s.material;
  fmt::print(
      "material:    {}: {} kg/m^2, stretch {:.4g} / {:.4g} N/m (warp / weft), shear {:.4g} N/m, "
      "damping {:.3g} N*s/m, drag {:.3g} kg/(m^2 s), friction {:.3g}\n",
      fabric.name == "default" ? "drape's defaults or the scene's [material]" : fabric.name,
      fabric.density, fabric.stretch_warp, fabric.stretch_weft, fabric.shear, fabric.damping,
      fabric.drag, fabric.friction);
  if (s.material.bending == BendingModel::kDihedral)
    fmt::print(
        "bending:     dihedral, B = {:.3g} / {:.3g} N*m (warp / weft): {} angle springs, {} "
        "hinges\n",
        s.material.bend_warp, s.material.bend_weft, m.angles.size(), m.hinges.size());
  else
    fmt::print("bending:     the report's skip-one springs, {} N/m\n", s.material.bend_spring);
  fmt::print("triangles:   {}\n", m.triangles.size() / 3);
  fmt::print("mass:        {:.6g} kg ({} kg/m^2)\n", m.total_mass, s.material.density);
  fmt::print("solver:      {}, dt = {:.6g} s ({} fps x {} substeps{})\n", s.simulation.solver,
             sim.dt(), s.simulation.fps, sim.resolved().substeps,
             s.simulation.auto_substeps() ? ", chosen by the solver: substeps = \"auto\"" : "");
  fmt::print("frames:      {} ({} s)\n", s.simulation.frame_count(), s.simulation.duration);
  fmt::print("pinned:      {} particles\n", sim.kinematics().pinned.size());
  for (const ColliderSettings& c : s.colliders) print_collider(c);
  print_contact(s);
  return 0;
}

}  // namespace

void add_info_command(CLI::App& parent) {
  const auto o = std::make_shared<InfoOptions>();
  CLI::App* cmd = parent.add_subcommand("info", "print a scene's particles, springs, dt and mass");
  cmd->add_option("scene", o->scene, "scene file or built-in name")->required();
  cmd->add_option("--set,-s", o->sets, "override a scene key: key.path=value");
  run_on_parse(*cmd, [o] { return info(*o); });
}

}  // namespace drape::cli
