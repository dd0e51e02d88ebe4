#include "lab_command.h"

#include <drape/drape.h>

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <utility>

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
      "  density {} kg/m^2, stretch {} / {} N/m (warp / weft), shear {:.4g} N/m, bending {} / {} "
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

namespace {

// Sample mean and standard deviation.
std::pair<double, double> mean_spread(const std::vector<double>& v) {
  double mean = 0.0, var = 0.0;
  for (double x : v) mean += x / double(v.size());
  for (double x : v) var += (x - mean) * (x - mean);
  return {mean, v.size() > 1 ? std::sqrt(var / double(v.size() - 1)) : 0.0};
}

// `--seeds N`: the test at seeds 1 .. N, one line each, then the mean and spread; the outputs
// are seed 1's.
DrapeResult drape_over_seeds(DrapeSetup setup, int seeds) {
  std::vector<double> dc, nodes;
  DrapeResult first;
  fmt::print("{:>6} {:>8} {:>6} {:>8}\n", "seed", "DC", "nodes", "frames");
  for (int k = 1; k <= seeds; ++k) {
    setup.seed = std::uint64_t(k);
    DrapeResult r = drape_test(setup);
    fmt::print("{:>6} {:>8.3f} {:>6} {:>8}\n", k, r.coefficient, r.nodes, r.frames);
    std::fflush(stdout);
    dc.push_back(r.coefficient);
    nodes.push_back(r.nodes);
    if (k == 1) first = std::move(r);
  }
  const auto [dc_mean, dc_sd] = mean_spread(dc);
  const auto [n_mean, n_sd] = mean_spread(nodes);
  fmt::print(
      "over {} seeds (waviness {} mm): DC = {:.3f} +- {:.3f} (min {:.3f}, max {:.3f}), "
      "nodes = {:.1f} +- {:.1f} (min {}, max {})\n",
      seeds, setup.waviness * 1e3, dc_mean, dc_sd, *std::min_element(dc.begin(), dc.end()),
      *std::max_element(dc.begin(), dc.end()), n_mean, n_sd,
      *std::min_element(nodes.begin(), nodes.end()), *std::max_element(nodes.begin(), nodes.end()));
  return first;
}

}  // namespace

int lab_drape(const DrapeOptions& o) {
  DrapeSetup setup;
  setup.material = o.material;
  setup.edge = o.edge;
  setup.ramp = o.ramp;
  setup.overrides = overrides_of(o.sets);
  setup.seed = o.seed;
  // Check the scene (and the material name) before anything is written.
  (void)load_scene_text(drape_scene(setup), "<lab drape>", "lab-drape", "", setup.overrides);
  const std::filesystem::path dir = o.out.empty()
                                        ? std::filesystem::path("out") / ("lab-drape-" + o.material)
                                        : std::filesystem::path(o.out);
  prepare_output(dir, o.force, kLabDrapeOutputs);
  fmt::print(
      "Cusick drape test: specimen {} mm on a {} mm support disk, gravity ramped over {} "
      "periods of the overhang's first bending mode\n",
      setup.specimen * 1e3, setup.disk * 1e3, setup.ramp);
  const DrapeResult r = o.seeds > 0 ? drape_over_seeds(setup, o.seeds) : drape_test(setup);
  const Settings& s = r.scene;
  print_material(s.material);
  fmt::print("  solver {}, dt {:.3g} s, grid spacing {} mm ({} particles), {} after {} frames\n",
             s.simulation.solver, s.simulation.dt(), 1e3 * s.cloth.width / (s.cloth.nu - 1),
             r.model.particle_count,
             r.at_rest ? std::string("at rest")
                       : fmt::format("shadow steady (DC within 0.0003 over 250 frames; "
                                     "fastest particle {:.2g} m/s)",
                                     r.speed),
             r.frames);
  fmt::print("shadow area {:.1f} cm^2, specimen {:.1f} cm^2, disk {:.1f} cm^2\n",
             r.shadow_area * 1e4, r.specimen_area * 1e4, r.disk_area * 1e4);
  fmt::print("drape coefficient DC = {:.3f}, nodes {}{}\n", r.coefficient, r.nodes,
             o.seeds > 0   ? " (seed 1)"
             : o.seed == 0 ? " (flat specimen)"
                           : fmt::format(" (seed {})", o.seed));
  const std::string png = (dir / "shadow.png").string(), obj = (dir / "frame_rest.obj").string();
  write_png_gray(png, r.image_size, r.image_size, r.shadow);
  write_obj(obj, r.model, r.state);
  fmt::print("wrote {} (top view, {:.2g} mm pixels) and {}\n", png, r.pixel * 1e3, obj);
  return 0;
}

}  // namespace drape::cli
