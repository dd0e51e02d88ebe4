// ASTM D1388 cantilever test. The strip is clamped on the platform (its particles at x <= 0 are
// held, two columns, so the slope at the edge is zero) and overhangs by L; at rest, the chord
// from the platform edge to the tip makes an angle that grows with Gamma = W g L^3 / B. For an
// inextensible elastica the chord angle is 41.5 degrees at Gamma = 8, which is why the standard
// reads the bending length c = L/2 there and reports G = W g c^3 = B.
//
// Settling: implicit Euler with steps of a fifth of the first mode's period over 2 pi and air
// drag near critical damping for that mode (omega_1 = 3.516 sqrt(B / (rho L^4)), the clamped
// beam's), scaled with the density so that the path to rest depends only on B / W like the rest
// state does.
#include <drape/error.h>
#include <drape/lab.h>
#include <drape/simulation.h>

#include "lab/lab_scene.h"
#include "scene/material_library.h"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>

namespace drape {

namespace {

// The rigidity a strip measures: warp or weft; on the bias, the grid's bending energy at 45
// degrees, 1/2 (B_warp kappa_uu^2 + B_weft kappa_vv^2) plus the twist hinges'
// 1/2 (B_warp + B_weft)/2 2 kappa_uv^2, with kappa_uu = kappa_vv = kappa_uv = kappa / 2, is
// 1/2 (B_warp + B_weft)/2 kappa^2.
double tested_rigidity(const CantileverSetup& setup, const MaterialSettings& m) {
  if (setup.bias) return 0.5 * (m.bend_warp + m.bend_weft);
  return setup.weft ? m.bend_weft : m.bend_warp;
}

// The [cloth] block of a strip along +x from x = -h to the overhang L, its centre line on z = 0.
// Straight (warp or weft): a grid of segments + 2 columns (x = -h, 0, h, ..., L), three
// particles across. Rows are independent beams for a strip bent along its length (the twist
// hinges stay flat), so two cells across carry the physics at any width; the width only sets
// the scale.
std::string straight_strip(const CantileverSetup& setup, double overhang, double h) {
  const int across = 3;
  const int columns = setup.segments + 2;  // x = -h (held), 0 (held, the edge), h, ..., L
  const std::string grid = setup.weft ? fmt::format("[{}, {}]", across, columns)
                                      : fmt::format("[{}, {}]", columns, across);
  const std::string size = setup.weft ? fmt::format("[{}, {}]", setup.width, overhang + h)
                                      : fmt::format("[{}, {}]", overhang + h, setup.width);
  return fmt::format("grid = {}\nsize = {}\ncenter = [{}, 0.0, 0.0]\nu_axis = {}\nv_axis = {}\n",
                     grid, size, 0.5 * (overhang - h),
                     setup.weft ? "[0.0, 0.0, 1.0]" : "[1.0, 0.0, 0.0]",
                     setup.weft ? "[1.0, 0.0, 0.0]" : "[0.0, 0.0, 1.0]");
}

// Bias: the grid turned by 45 degrees about y, cells of side h / sqrt(2), so that the strip's
// centre line runs along the cell diagonals with a particle every h, as on a straight strip.
// The strip is an `outline` whose four sides lie on lines of grid corners along the cell
// diagonals, i + j = const (the clamp line and the free end) and j - i = const (the long
// sides), each with an even constant: those are the lines along which the checkerboard's cells
// are cut, so the grid keeps the triangles on the inner side and every side is straight. One
// unit of i + j is h/2 along x, one unit of j - i is h/2 across; the strip is round(W / h) h
// wide.
std::string bias_strip(const CantileverSetup& setup, double h) {
  const double a = h / std::sqrt(2.0), c = 1.0 / std::sqrt(2.0);
  const int s = setup.segments;
  const int k = std::max(1, int(std::lround(setup.width / h)));
  const int q1 = k % 2 == 0 ? -k : -(k + 1), q2 = q1 + 2 * k;  // long sides, j - i
  const int edge = std::max(q2, -q1) + 2;                      // the platform edge, i + j
  const int n = std::max(edge + 2 * s - q1, edge + 2 * s + q2) / 2 + 1;
  const double half = 0.5 * (n - 1) * a;
  // Sheet coordinates (along u, v from the grid's centre) of the corner point with i + j = p,
  // j - i = q.
  auto sheet = [&](double p, double q) {
    return std::array<double, 2>{0.5 * (p - q) * a - half, 0.5 * (p + q) * a - half};
  };
  const Vec3 u(c, 0.0, -c), v(c, 0.0, c);  // turned 45 degrees about y: u + v along +x
  const std::array<double, 2> origin = sheet(edge, 0.5 * (q1 + q2));  // x = 0 on the centre line
  const Vec3 centre = -(origin[0] * u + origin[1] * v);
  std::string outline;
  for (const auto& [p, q] :
       {std::pair{edge - 2, q1}, {edge + 2 * s, q1}, {edge + 2 * s, q2}, {edge - 2, q2}}) {
    const std::array<double, 2> corner = sheet(p, q);
    outline += fmt::format("{}[{}, {}]", outline.empty() ? "" : ", ", corner[0], corner[1]);
  }
  return fmt::format(
      "grid = [{0}, {0}]\nsize = [{1}, {1}]\ncenter = [{2}, 0.0, {3}]\nu_axis = [{4}, 0.0, "
      "{5}]\nv_axis = [{4}, 0.0, {4}]\noutline = [{6}]\n",
      n, (n - 1) * a, centre.x(), centre.z(), c, -c, outline);
}

std::string cantilever_scene_for(const CantileverSetup& setup, double overhang,
                                 const MaterialSettings& m) {
  const double rigidity = tested_rigidity(setup, m);
  const double h = overhang / setup.segments;
  MaterialSettings tested = m;  // the mode of the tested direction
  tested.bend_warp = tested.bend_weft = rigidity;
  const double omega = detail::lab_first_mode(tested, overhang);
  return fmt::format(
      R"(# ASTM D1388 cantilever, generated by `drape lab cantilever`.
description = "cantilever: {} {} strip, overhang {:.4g} m"

{}
[cloth]
material = "{}"
{}
[material]
drag = {}  # N*s/m^3: about critical damping of the first bending mode

[[pin]]
select = "box:-1e9,-1e9,-1e9,{},1e9,1e9"  # the strip on the platform: x <= 0 (the edge: its bending bakes there)

[output]
obj = false
)",
      setup.material,
      setup.bias   ? "bias"
      : setup.weft ? "weft"
                   : "warp",
      overhang, detail::lab_simulation_section(omega, 1e-7), setup.material,
      setup.bias ? bias_strip(setup, h) : straight_strip(setup, overhang, h),
      2.0 * m.density * omega, 1e-6 * h);
}

}  // namespace

void check_cantilever_setup(const CantileverSetup& setup) {
  if (setup.segments < 4 || setup.segments > 2000)
    throw Error(
        ErrorKind::kInput,
        fmt::format("lab cantilever: segments must be from 4 to 2000, not {}", setup.segments));
  if (!(std::isfinite(setup.width) && setup.width > 0.0 && setup.width <= 1.0))
    throw Error(ErrorKind::kInput,
                fmt::format("lab cantilever: width must be a strip width in metres above 0 and "
                            "at most 1, not {}",
                            setup.width));
  if (setup.weft && setup.bias)
    throw Error(ErrorKind::kInput, "lab cantilever: a strip is weft or bias, not both");
}

// The time step and drag follow the material as run: the library entry with the overrides.
std::string cantilever_scene(const CantileverSetup& setup, double overhang) {
  check_cantilever_setup(setup);
  if (!(std::isfinite(overhang) && overhang > 0.0))
    throw Error(ErrorKind::kInput,
                fmt::format("lab cantilever: the overhang must be a length in metres above 0, "
                            "not {}",
                            overhang));
  const Settings probe =
      load_scene_text(cantilever_scene_for(setup, overhang, detail::find_material(setup.material)),
                      "<lab cantilever>", "lab-cantilever", "", setup.overrides);
  return cantilever_scene_for(setup, overhang, probe.material);
}

CantileverShape cantilever_shape(const Settings& scene, double overhang) {
  Simulation sim(scene);
  const MaterialSettings& m = scene.material;
  const double omega = detail::lab_first_mode(m, overhang);
  CantileverShape out;
  out.overhang = overhang;
  out.frames = settle(sim, 1e-6 * overhang * omega, 20000);
  const Model& model = sim.model();
  double far = -1e300;
  for (double x : model.rest_x) far = std::max(far, x);
  double tx = 0.0, ty = 0.0;
  int count = 0;
  for (std::size_t i = 0; i < model.particle_count; ++i)
    if (model.rest_x[i] > far - 1e-9 * overhang) {
      tx += sim.state().x[i];
      ty += sim.state().y[i];
      ++count;
    }
  out.tip_reach = tx / count;
  out.tip_drop = -ty / count;
  out.chord_angle = std::atan2(out.tip_drop, out.tip_reach) * 180.0 / 3.14159265358979323846;
  return out;
}

CantileverResult cantilever_test(const CantileverSetup& setup) {
  check_cantilever_setup(setup);
  CantileverResult r;
  auto scene_for = [&setup](double overhang) {
    return load_scene_text(cantilever_scene(setup, overhang), "<lab cantilever>", "lab-cantilever",
                           "", setup.overrides);
  };
  // The material as run (overrides included) gives the elastica's guess L = 2 (B / W g)^(1/3).
  const Settings probe = scene_for(0.05);
  const MaterialSettings& m = probe.material;
  r.weight = m.density * probe.simulation.gravity.norm();
  r.material_rigidity = tested_rigidity(setup, m);
  if (!(r.material_rigidity > 0.0))
    throw Error(ErrorKind::kInput,
                "lab cantilever: the material has no bending rigidity "
                "(material.bend_warp / bend_weft = 0)");
  const double guess = 2.0 * std::cbrt(r.material_rigidity / r.weight);
  auto angle_at = [&](double overhang) {
    r.scene = scene_for(overhang);
    r.tries.push_back(cantilever_shape(r.scene, overhang));
    return r.tries.back().chord_angle - kCantileverAngle;
  };
  // Bracket the root in log L, then regula falsi (Illinois) on log L.
  double lo = std::log(0.97 * guess), hi = std::log(1.03 * guess);
  double flo = angle_at(std::exp(lo)), fhi = angle_at(std::exp(hi));
  for (int k = 0; k < 20 && flo > 0.0; ++k) flo = angle_at(std::exp(lo -= 0.2));
  for (int k = 0; k < 20 && fhi < 0.0; ++k) fhi = angle_at(std::exp(hi += 0.2));
  if (flo > 0.0 || fhi < 0.0)
    throw Error(ErrorKind::kInput, "lab cantilever: no overhang reaches the 41.5 degree line");
  double x = hi, fx = fhi;
  int side = 0;
  for (int it = 0; it < 40 && std::abs(fx) > 0.01; ++it) {
    x = (lo * fhi - hi * flo) / (fhi - flo);
    fx = angle_at(std::exp(x));
    if (fx * fhi > 0.0) {
      hi = x, fhi = fx;
      if (side == 1) flo *= 0.5;
      side = 1;
    } else {
      lo = x, flo = fx;
      if (side == -1) fhi *= 0.5;
      side = -1;
    }
  }
  r.overhang = std::exp(x);
  r.bending_length = 0.5 * r.overhang;
  r.rigidity = r.weight * std::pow(r.bending_length, 3);
  return r;
}

}  // namespace drape
