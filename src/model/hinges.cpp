// Hinge stiffness from a bending rigidity B (N*m per unit width, energy density 1/2 B kappa^2).
//
// Bend a flat mesh into a cylinder of curvature kappa whose axis runs along an edge e. The
// strips of triangles between edge lines parallel to the axis stay flat, and each such edge
// folds by theta = kappa d, d the distance between the lines; its two triangles cover
// A1 + A2 = |e| d. With k = B |e|^2 / (A1 + A2) the hinge stores 1/2 k theta^2 =
// 1/2 B kappa^2 (A1 + A2): exactly the continuum energy of the area it stands for. This is the
// discrete-shells energy (Grinspun et al. 2003) with its constant fixed by that identity (their
// h_e is a third of the heights, which makes it 3x stiffer than B).
//
// That identity holds for imposed smooth shapes, but hinges alone are too soft under load: a
// cell transmits a bending moment across its diagonal, whose hinge folds in series with the
// edge hinges (a clamped strip on a grid sagged 20-40% more than the beam solution at any
// resolution). Grids therefore bend through angle springs along rows and columns, and keep a
// hinge only on the cell diagonals, for twist: with the diagonals alternating cell to cell
// (grid.cpp) a diagonal hinge folds by -+sqrt(2) h kappa_uv, storing 2 B kappa_uv^2 per unit
// area with the formula above; the factor 1/2 the grid passes makes the total
// 1/2 B (kappa_uu^2 + kappa_vv^2 + 2 kappa_uv^2) = 1/2 B (kappa_1^2 + kappa_2^2), the same for
// every bending direction. `factor` 0 skips an edge.
//
// Anisotropy: the hinge bends the sheet across the edge, along n (in the rest plane,
// perpendicular to e); B(n) = B_warp cos^2 phi + B_weft sin^2 phi, phi the angle from warp.
#include "model/hinges.h"

#include "model/dihedral.h"

#include <algorithm>
#include <map>

namespace drape::detail {

void build_hinges(Model& m, const MaterialSettings& mat, const Vec3& warp,
                  const std::function<double(std::int32_t, std::int32_t)>& factor) {
  auto pos = [&m](std::int32_t k) { return Vec3(m.rest_x[k], m.rest_y[k], m.rest_z[k]); };
  struct Side {
    std::int32_t from, to, wing;
  };
  std::map<std::pair<std::int32_t, std::int32_t>, std::vector<Side>> edges;
  const std::size_t tri_count = m.triangles.size() / 3;
  for (std::size_t t = 0; t < tri_count; ++t) {
    const std::int32_t* v = &m.triangles[3 * t];
    for (int e = 0; e < 3; ++e) {
      const std::int32_t a = v[e], b = v[(e + 1) % 3];
      edges[{std::min(a, b), std::max(a, b)}].push_back({a, b, v[(e + 2) % 3]});
    }
  }
  Hinges& h = m.hinges;
  for (const auto& [key, sides] : edges) {
    if (sides.size() != 2) continue;  // a border (no hinge: moment-free) or a non-manifold edge
    const Side& s0 = sides[0];
    const std::int32_t a = s0.from, b = s0.to, c = s0.wing, d = sides[1].wing;
    const Vec3 xa = pos(a), xb = pos(b), xc = pos(c), xd = pos(d);
    double theta0 = 0.0;
    Vec3 grad[4];
    const double scale = factor(a, b);
    if (scale == 0.0 || !dihedral(xa, xb, xc, xd, theta0, grad)) continue;
    const Vec3 e = xb - xa;
    const Vec3 n1 = (xc - xa).cross(xc - xb), n2 = (xd - xb).cross(xd - xa);
    const double areas = 0.5 * (n1.norm() + n2.norm());
    // Bending direction: in the mean plane of the two triangles, across the edge.
    const Vec3 across = (n1.normalized() + n2.normalized()).cross(e).normalized();
    const Vec3 w = (warp - warp.dot((n1 + n2).normalized()) * (n1 + n2).normalized());
    const double cos2 = w.squaredNorm() > 1e-12 ? std::pow(across.dot(w.normalized()), 2) : 0.5;
    const double rigidity = mat.bend_warp * cos2 + mat.bend_weft * (1.0 - cos2);
    h.a.push_back(a);
    h.b.push_back(b);
    h.c.push_back(c);
    h.d.push_back(d);
    h.rest_angle.push_back(theta0);
    h.stiffness.push_back(scale * rigidity * e.squaredNorm() / areas);
  }
}

}  // namespace drape::detail
