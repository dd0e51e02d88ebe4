#include "lab_commands.h"

#include <drape/drape.h>

#include <fmt/format.h>
#include <cmath>
#include <filesystem>

namespace drape::cli {

namespace {

std::vector<Override> overrides_of(const std::vector<std::string>& sets) {
  std::vector<Override> out;
  for (const std::string& s : sets) out.push_back(parse_override(s));
  return out;
}

void print_material(const MaterialSettings& m) {
  fmt::print("material {}: {}\n  source: {}\n", m.name, m.description, m.source);
  fmt::print(
      "  density {} kg/m^2, stretch {} / {} N/m (warp / weft), shear {} N/m, bending {} / {} "
      "N*m, friction {}\n",
      m.density, m.stretch_warp, m.stretch_weft, m.shear, m.bend_warp, m.bend_weft, m.friction);
}

}  // namespace

int list_materials() {
  fmt::print("{:<16} {:>8} {:>9} {:>9} {:>9} {:>9} {:>6}  {}\n", "name", "kg/m^2", "S warp",
             "S weft", "B warp", "B weft", "c cm", "description");
  for (const MaterialSettings& m : material_library()) {
    const double c = std::cbrt(m.bend_warp / (m.density * 9.81));
    fmt::print("{:<16} {:>8.3f} {:>9.4g} {:>9.4g} {:>9.3g} {:>9.3g} {:>6.2f}  {}\n", m.name,
               m.density, m.stretch_warp, m.stretch_weft, m.bend_warp, m.bend_weft, 100.0 * c,
               m.description);
  }
  fmt::print(
      "S: stretch modulus (N/m); B: bending rigidity (N*m); c = (B / (rho g))^(1/3), the "
      "warp bending length\n");
  return 0;
}

int lab_cantilever(const CantileverOptions& o) {
  CantileverSetup setup;
  setup.material = o.material;
  setup.weft = o.direction == "weft";
  setup.bias = o.direction == "bias";
  setup.segments = o.segments;
  setup.overrides = overrides_of(o.sets);
  const CantileverResult r = cantilever_test(setup);
  const Settings& s = r.scene;
  fmt::print("ASTM D1388 cantilever, {} direction, strip {} mm wide\n", o.direction,
             setup.width * 1e3);
  print_material(s.material);
  fmt::print("  solver {}, dt {:.3g} s, {} segments along the overhang, clamped on the platform\n",
             s.simulation.solver, s.simulation.dt(), setup.segments);
  fmt::print("{:>12} {:>12} {:>10} {:>8}\n", "overhang mm", "tip drop mm", "angle deg", "frames");
  for (const CantileverShape& t : r.tries)
    fmt::print("{:>12.3f} {:>12.3f} {:>10.3f} {:>8}\n", t.overhang * 1e3, t.tip_drop * 1e3,
               t.chord_angle, t.frames);
  fmt::print("overhang at {} degrees: {:.2f} mm\n", kCantileverAngle, r.overhang * 1e3);
  fmt::print("bending length c = overhang / 2: {:.2f} mm\n", r.bending_length * 1e3);
  fmt::print("flexural rigidity G = W g c^3: {:.4g} N*m  (W g = {:.4g} N/m^2)\n", r.rigidity,
             r.weight);
  fmt::print("material B ({}): {:.4g} N*m, G / B = {:.4f}\n", o.direction, r.material_rigidity,
             r.rigidity / r.material_rigidity);
  return 0;
}

int lab_drape(const DrapeOptions& o) {
  DrapeSetup setup;
  setup.material = o.material;
  setup.edge = o.edge;
  setup.overrides = overrides_of(o.sets);
  // Check the scene (and the material name) before anything is written.
  (void)load_scene_text(drape_scene(setup), "<lab drape>", "lab-drape", "", setup.overrides);
  const std::filesystem::path dir = o.out.empty()
                                        ? std::filesystem::path("out") / ("lab-drape-" + o.material)
                                        : std::filesystem::path(o.out);
  prepare_output(dir, o.force, kLabDrapeOutputs);
  const DrapeResult r = drape_test(setup);
  const Settings& s = r.scene;
  fmt::print("Cusick drape test: specimen {} mm on a {} mm support disk\n", setup.specimen * 1e3,
             setup.disk * 1e3);
  print_material(s.material);
  fmt::print(
      "  solver {}, dt {:.3g} s, grid spacing {} mm ({} particles), at rest after {} "
      "frames\n",
      s.simulation.solver, s.simulation.dt(), 1e3 * s.cloth.width / (s.cloth.nu - 1),
      r.model.particle_count, r.frames);
  fmt::print("shadow area {:.1f} cm^2, specimen {:.1f} cm^2, disk {:.1f} cm^2\n",
             r.shadow_area * 1e4, r.specimen_area * 1e4, r.disk_area * 1e4);
  fmt::print("drape coefficient DC = {:.3f}, nodes {}\n", r.coefficient, r.nodes);
  const std::string png = (dir / "shadow.png").string(), obj = (dir / "frame_rest.obj").string();
  write_png_gray(png, r.image_size, r.image_size, r.shadow);
  write_obj(obj, r.model, r.state);
  fmt::print("wrote {} (top view, {:.2g} mm pixels) and {}\n", png, r.pixel * 1e3, obj);
  return 0;
}

}  // namespace drape::cli
