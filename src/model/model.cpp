// The model bake: grid or mesh -> particles, lumped masses, springs with physical stiffness.
//
// Stiffness mapping. A spring stands for a strip of fabric of width w (its share of the sheet
// across it) and rest length l. A membrane of stretch modulus S (N/m: force per unit width per
// unit strain) pulls on that strip with F = S w (dL / l), so the spring constant is k = S w / l.
// On a square grid k = S whatever the spacing, which keeps the sheet's behaviour when the grid
// is refined; springs on the border rows or columns carry half a strip. Shear is carried by the
// cell diagonals. Under a shear gamma (engineering strain) the diagonal of a dx x dy cell, of
// length l, stretches by +-gamma dx dy / l, so two crossed diagonals of k = G l^2 / (2 dx dy)
// store 1/2 G gamma^2 dx dy: the energy of a membrane of shear modulus G over the cell. With
// `diagonals = "shared"` a cell keeps only the diagonal its two triangles share, alternating
// from cell to cell (the checkerboard below), with k = G l^2 / (dx dy). (A diagonal also
// stretches by (e_u dx^2 + e_v dy^2) / l under the normal strains; the cross term with gamma
// has opposite signs on the two diagonal directions and cancels over a pair of cells.) Crossed
// diagonals resist folding a cell along the triangles' shared edge, which shortens the other
// diagonal by l (1 - cos(theta / 2)) at a fold angle theta: a spurious bending stiffness of
// order G h^2 that locks coarse grids (it raised the Cusick drape coefficient of cotton
// shirting from 0.59 to 0.73 at 1 cm). The lab's drape test uses shared diagonals.
// Damping uses the same share: c = eta w / l for a viscous modulus eta (N*s/m). Warp (u) and
// weft (v) moduli may differ: grid rows take the warp's, columns the weft's, and a mesh edge at
// angle phi from u takes S_warp cos^2 phi + S_weft sin^2 phi.
//
// Bending ("dihedral", the default) has a true rigidity B (N*m). On a grid, each row and column
// is a chain of angle springs (bend_elements.h) with k = B w / h, which store 1/2 B w h kappa^2
// for a curvature kappa along the row: the energy of the strip of width w and length h they
// stand for. The twist that rows and columns do not see is carried by a dihedral hinge across
// each cell diagonal (hinges.cpp). A mesh cloth has a dihedral hinge on every interior edge.
// ("springs" keeps the report's skip-one springs, which have no linear rigidity.)
#include <drape/error.h>
#include <drape/model.h>
#include <drape/scene.h>
#include <drape/state.h>

#include "io/obj_reader.h"
#include "model/hinges.h"
#include "model/selectors.h"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <map>

namespace drape {

namespace {

void add_spring(Model& m, std::int32_t a, std::int32_t b, double share, SpringKind kind,
                double modulus, double viscosity) {
  const double dx = m.rest_x[a] - m.rest_x[b], dy = m.rest_y[a] - m.rest_y[b],
               dz = m.rest_z[a] - m.rest_z[b];
  Springs& s = m.springs;
  s.a.push_back(a);
  s.b.push_back(b);
  s.rest.push_back(std::sqrt(dx * dx + dy * dy + dz * dz));
  s.stiffness.push_back(modulus * share);
  s.damping.push_back(viscosity * share);
  s.kind.push_back(kind);
}

// Angle springs rest straight; where a disk's snapped border bends a row, there is none.
void add_angle_spring(Model& m, std::int32_t a, std::int32_t b, std::int32_t c, double k) {
  const Vec3 xa(m.rest_x[a], m.rest_y[a], m.rest_z[a]), xb(m.rest_x[b], m.rest_y[b], m.rest_z[b]),
      xc(m.rest_x[c], m.rest_y[c], m.rest_z[c]);
  if (((xc - xb).normalized() - (xb - xa).normalized()).norm() > 1e-9) return;
  m.angles.a.push_back(a);
  m.angles.b.push_back(b);
  m.angles.c.push_back(c);
  m.angles.stiffness.push_back(k);
}

void resize_particles(Model& m, std::size_t n) {
  m.particle_count = n;
  for (auto* v : {&m.rest_x, &m.rest_y, &m.rest_z, &m.mass, &m.area, &m.u, &m.v}) v->assign(n, 0.0);
}

// Even-odd rule: is (u, v) inside the closed polygon?
bool inside_polygon(const std::vector<std::array<double, 2>>& poly, double u, double v) {
  bool inside = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const double ui = poly[i][0], vi = poly[i][1], uj = poly[j][0], vj = poly[j][1];
    if ((vi > v) != (vj > v) && u < (uj - ui) * (v - vi) / (vj - vi) + ui) inside = !inside;
  }
  return inside;
}

// Distance from (u, v) to the closed polygon's border.
double distance_to_polygon(const std::vector<std::array<double, 2>>& poly, double u, double v) {
  double best = 1e300;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const double eu = poly[i][0] - poly[j][0], ev = poly[i][1] - poly[j][1];
    const double length2 = eu * eu + ev * ev;
    const double t =
        length2 > 0.0
            ? std::clamp(((u - poly[j][0]) * eu + (v - poly[j][1]) * ev) / length2, 0.0, 1.0)
            : 0.0;
    best = std::min(best, std::hypot(u - poly[j][0] - t * eu, v - poly[j][1] - t * ev));
  }
  return best;
}

// A cell's two triangles, as bits of its entry in grid_cells: the first and second triangle of
// the cell in the order build_grid emits them. The cell diagonal alternates (a checkerboard):
// cells with i + j even are cut along (i, j)-(i+1, j+1), the others along (i+1, j)-(i, j+1).
constexpr std::uint8_t kFirstTriangle = 1, kSecondTriangle = 2, kWholeCell = 3;

// Which triangles of a grid are cloth: all of them for a rectangle; for a disk the cells whose
// centre lies inside the ellipse inscribed in the sheet (a circle for a square sheet); for a
// polygon the cells whose centre lies inside it (the border follows the cells: a staircase), and
// of the cells whose centre lies on its border, the triangle whose centroid is inside. So a side
// that runs through cell corners along the cell diagonals (at 45 degrees on a square grid, on
// every second diagonal line of corners) is cut straight along them.
std::vector<std::uint8_t> grid_cells(const ClothSettings& c) {
  const int nu = c.nu, nv = c.nv;
  std::vector<std::uint8_t> kept(std::size_t(nu - 1) * std::size_t(nv - 1), kWholeCell);
  if (c.shape == ClothShape::kRectangle) return kept;
  const double du = c.width / (nu - 1), dv = c.height / (nv - 1);
  const double on_border = 1e-6 * std::min(du, dv);
  auto inside = [&c](double u, double v) { return inside_polygon(c.outline, u, v); };
  for (int j = 0; j + 1 < nv; ++j)
    for (int i = 0; i + 1 < nu; ++i) {
      std::uint8_t& cell = kept[std::size_t(j) * std::size_t(nu - 1) + std::size_t(i)];
      if (c.shape == ClothShape::kDisk) {
        const double x = (2.0 * i + 1.0) / (nu - 1) - 1.0, y = (2.0 * j + 1.0) / (nv - 1) - 1.0;
        cell = x * x + y * y <= 1.0 ? kWholeCell : 0;
        continue;
      }
      // Sheet coordinates of a point at (a, b) cells from the cell's corner (i, j).
      auto at = [&](double a, double b) {
        return std::array<double, 2>{(i + a) * du - 0.5 * c.width, (j + b) * dv - 0.5 * c.height};
      };
      const auto centre = at(0.5, 0.5);
      if (distance_to_polygon(c.outline, centre[0], centre[1]) > on_border) {
        cell = inside(centre[0], centre[1]) ? kWholeCell : 0;
        continue;
      }
      const bool even = (i + j) % 2 == 0;
      const auto first = even ? at(1.0 / 3.0, 2.0 / 3.0) : at(1.0 / 3.0, 1.0 / 3.0);
      const auto second = even ? at(2.0 / 3.0, 1.0 / 3.0) : at(2.0 / 3.0, 2.0 / 3.0);
      cell = 0;
      for (const auto& [point, bit] : {std::pair{first, kFirstTriangle}, {second, kSecondTriangle}})
        if (distance_to_polygon(c.outline, point[0], point[1]) > on_border &&
            inside(point[0], point[1]))
          cell |= bit;
    }
  return kept;
}

// Moves the particles on the border of a disk-shaped grid radially onto the ellipse, so that
// the outline is smooth and the specimen has its nominal size at any resolution.
template <class Cell>
void snap_to_outline(const ClothSettings& c, Model& m, Cell cell) {
  const int nu = c.nu, nv = c.nv;
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const int around =
          int(cell(i - 1, j - 1)) + int(cell(i, j - 1)) + int(cell(i - 1, j)) + int(cell(i, j));
      if (around == 0 || around == 4) continue;  // off the cloth, or inside it
      const double x = 2.0 * i / (nu - 1) - 1.0, y = 2.0 * j / (nv - 1) - 1.0;
      const double r = std::hypot(x, y);
      if (r < 1e-12) continue;
      const Vec3 p =
          c.center + (0.5 * c.width * x / r) * c.u_axis + (0.5 * c.height * y / r) * c.v_axis;
      const std::size_t k = std::size_t(j) * std::size_t(nu) + std::size_t(i);
      m.rest_x[k] = p.x(), m.rest_y[k] = p.y(), m.rest_z[k] = p.z();
    }
}

// Renumbers a grid built on all nu x nv positions to the particles that some cell uses, and
// records each particle's grid index for the selectors.
void compact_grid(Model& m, const std::vector<std::uint8_t>& used) {
  std::vector<std::int32_t> index(m.particle_count, -1);
  std::int32_t next = 0;
  for (std::size_t i = 0; i < m.particle_count; ++i)
    if (used[i]) {
      index[i] = next;
      m.grid_index.push_back(std::int32_t(i));
      for (auto* v : {&m.rest_x, &m.rest_y, &m.rest_z, &m.mass, &m.area, &m.u, &m.v})
        (*v)[std::size_t(next)] = (*v)[i];
      ++next;
    }
  m.particle_count = std::size_t(next);
  for (auto* v : {&m.rest_x, &m.rest_y, &m.rest_z, &m.mass, &m.area, &m.u, &m.v})
    v->resize(m.particle_count);
  for (auto* list :
       {&m.springs.a, &m.springs.b, &m.triangles, &m.angles.a, &m.angles.b, &m.angles.c})
    for (std::int32_t& p : *list) p = index[std::size_t(p)];
}

void build_grid(const Settings& s, Model& m) {
  const ClothSettings& c = s.cloth;
  const MaterialSettings& mat = s.material;
  const int nu = c.nu, nv = c.nv;
  const double dx = c.width / (nu - 1), dy = c.height / (nv - 1);
  m.grid_nu = nu;
  m.grid_nv = nv;
  resize_particles(m, std::size_t(nu) * std::size_t(nv));
  auto id = [nu](int i, int j) { return std::int32_t(j * nu + i); };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const Vec3 p =
          c.center + (i * dx - 0.5 * c.width) * c.u_axis + (j * dy - 0.5 * c.height) * c.v_axis;
      const std::int32_t k = id(i, j);
      m.rest_x[k] = p.x();
      m.rest_y[k] = p.y();
      m.rest_z[k] = p.z();
      m.u[k] = double(i) / (nu - 1);
      m.v[k] = 1.0 - double(j) / (nv - 1);
    }
  const std::vector<std::uint8_t> kept = grid_cells(c);
  // The triangles of cell (i, j) that are cloth (kFirstTriangle | kSecondTriangle), 0 off it.
  auto triangles_of = [&kept, nu, nv](int i, int j) -> std::uint8_t {
    if (i < 0 || j < 0 || i + 1 >= nu || j + 1 >= nv) return 0;
    return kept[std::size_t(j) * std::size_t(nu - 1) + std::size_t(i)];
  };
  auto cell = [&triangles_of](int i, int j) { return triangles_of(i, j) != 0; };
  // Which sides of a cell its kept triangles contain. With i + j even the first triangle is
  // (00, 01, 11): the left and top sides; the second (00, 11, 10): right and bottom. With i + j
  // odd the first is (00, 01, 10): left and bottom; the second (10, 01, 11): top and right.
  enum class Side { kLeft, kBottom, kRight, kTop };
  auto has_side = [&triangles_of](int i, int j, Side side) {
    const std::uint8_t t = triangles_of(i, j);
    if (t == kWholeCell || t == 0) return t != 0;
    const bool even = (i + j) % 2 == 0, first = t == kFirstTriangle;
    switch (side) {
      case Side::kLeft:
        return first;
      case Side::kRight:
        return !first;
      case Side::kBottom:
        return even != first;
      case Side::kTop:
        return even == first;
    }
    return false;
  };
  // The corner of a half cell that its triangle leaves out (-1 for a whole cell).
  auto missing_corner = [&triangles_of, &id](int i, int j) {
    const std::uint8_t t = triangles_of(i, j);
    if (t == kWholeCell) return std::int32_t(-1);
    const bool even = (i + j) % 2 == 0, first = t == kFirstTriangle;
    return even ? (first ? id(i + 1, j) : id(i, j + 1)) : (first ? id(i + 1, j + 1) : id(i, j));
  };
  std::vector<std::uint8_t> used(m.particle_count, 0);
  for (int j = 0; j + 1 < nv; ++j)
    for (int i = 0; i + 1 < nu; ++i)
      if (cell(i, j))
        for (std::int32_t k : {id(i, j), id(i + 1, j), id(i, j + 1), id(i + 1, j + 1)})
          if (k != missing_corner(i, j)) used[std::size_t(k)] = 1;
  if (c.shape == ClothShape::kDisk) snap_to_outline(c, m, cell);
  // Each whole cell's area goes a quarter to each corner: the average of its two
  // triangulations, so the lumped masses are symmetric (corners 1/4, edges 1/2, interior 1
  // cell). A half cell's triangle gives a third of its area to each of its corners.
  auto rest = [&m](std::int32_t k) { return Vec3(m.rest_x[k], m.rest_y[k], m.rest_z[k]); };
  for (int j = 0; j + 1 < nv; ++j)
    for (int i = 0; i + 1 < nu; ++i) {
      if (!cell(i, j)) continue;
      const std::int32_t q[4] = {id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)};
      const double area = 0.5 * (rest(q[2]) - rest(q[0])).cross(rest(q[3]) - rest(q[1])).norm();
      if (triangles_of(i, j) == kWholeCell) {
        for (std::int32_t k : q) m.area[k] += 0.25 * area;
        continue;
      }
      for (std::int32_t k : q)
        if (k != missing_corner(i, j)) m.area[k] += area / 6.0;
    }

  // A row spring stands for half of each cloth cell beside it (dy/2 above, dy/2 below), so the
  // border of the sheet, straight or not, carries half a strip; likewise for columns. A half
  // cell counts for the sides of its triangle: a right triangle with legs dx, dy under a strain
  // e along its dx leg stores 1/2 S e^2 (dx dy / 2), which a spring of width dy/2 along that leg
  // stores too.
  std::vector<double> row_width(m.particle_count, 0.0), col_width(m.particle_count, 0.0);
  std::vector<std::int32_t> horizontal(m.particle_count, -1), vertical(m.particle_count, -1),
      diagonal(m.particle_count, -1), crossing(m.particle_count, -1);
  auto next = [&m] { return std::int32_t(m.springs.size()); };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i + 1 < nu; ++i) {
      const double w =
          0.5 * dy *
          (double(has_side(i, j - 1, Side::kTop)) + double(has_side(i, j, Side::kBottom)));
      if (w == 0.0) continue;
      row_width[id(i, j)] = w;
      horizontal[id(i, j)] = next();
      add_spring(m, id(i, j), id(i + 1, j), w / dx, SpringKind::kStructural, mat.stretch_warp,
                 mat.damping);
    }
  for (int j = 0; j + 1 < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const double w =
          0.5 * dx *
          (double(has_side(i - 1, j, Side::kRight)) + double(has_side(i, j, Side::kLeft)));
      if (w == 0.0) continue;
      col_width[id(i, j)] = w;
      vertical[id(i, j)] = next();
      add_spring(m, id(i, j), id(i, j + 1), w / dy, SpringKind::kStructural, mat.stretch_weft,
                 mat.damping);
    }
  // Shear (see the top of the file). Crossed: both diagonals of a whole cell, each with
  // k = G (dx^2 + dy^2) / (2 dx dy). Shared: only the diagonal its triangles share, with twice
  // that; but the cells of a disk's border, whose corners were moved onto the outline, keep
  // both: they are general quadrilaterals, some with a nearly flat triangle whose apex one
  // diagonal alone leaves floppy (the hem then never came to rest). A half cell has only the
  // diagonal it is cut along, with the crossed k: its triangle's half of the cell's shear.
  const double crossed_share = (dx * dx + dy * dy) / (2.0 * dx * dy);
  auto on_outline = [&](int i, int j) {  // a corner of a cell off the disk: moved onto it
    return !cell(i - 1, j - 1) || !cell(i, j - 1) || !cell(i - 1, j) || !cell(i, j);
  };
  for (int j = 0; j + 1 < nv; ++j)
    for (int i = 0; i + 1 < nu; ++i) {
      if (!cell(i, j)) continue;
      const bool whole = triangles_of(i, j) == kWholeCell, even = (i + j) % 2 == 0;
      const bool crossed =
          whole && (!c.shared_diagonals || (c.shape == ClothShape::kDisk &&
                                            (on_outline(i, j) || on_outline(i + 1, j) ||
                                             on_outline(i, j + 1) || on_outline(i + 1, j + 1))));
      const double share = whole && !crossed ? 2.0 * crossed_share : crossed_share;
      if (even || crossed) {
        diagonal[id(i, j)] = next();
        add_spring(m, id(i, j), id(i + 1, j + 1), share, SpringKind::kShear, mat.shear,
                   mat.damping);
      }
      if (!even || crossed) {
        crossing[id(i, j)] = next();
        add_spring(m, id(i + 1, j), id(i, j + 1), share, SpringKind::kShear, mat.shear,
                   mat.damping);
      }
    }
  // Bending along rows and columns, where two consecutive segments exist: the report's
  // skip-one springs (k = bend w / 2h) or angle springs (k = B w / h, see the top of the file),
  // w the mean of the two segments' strips.
  const bool springs = mat.bending == BendingModel::kSprings;
  for (int j = 0; j < nv; ++j)
    for (int i = 1; i + 1 < nu; ++i) {
      const double w = 0.5 * (row_width[id(i - 1, j)] + row_width[id(i, j)]);
      if (row_width[id(i - 1, j)] == 0.0 || row_width[id(i, j)] == 0.0) continue;
      if (springs)
        add_spring(m, id(i - 1, j), id(i + 1, j), w / (2 * dx), SpringKind::kBending,
                   mat.bend_spring, mat.damping);
      else
        add_angle_spring(m, id(i - 1, j), id(i, j), id(i + 1, j), mat.bend_warp * w / dx);
    }
  for (int j = 1; j + 1 < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const double w = 0.5 * (col_width[id(i, j - 1)] + col_width[id(i, j)]);
      if (col_width[id(i, j - 1)] == 0.0 || col_width[id(i, j)] == 0.0) continue;
      if (springs)
        add_spring(m, id(i, j - 1), id(i, j + 1), w / (2 * dy), SpringKind::kBending,
                   mat.bend_spring, mat.damping);
      else
        add_angle_spring(m, id(i, j - 1), id(i, j), id(i, j + 1), mat.bend_weft * w / dy);
    }
  // Two triangles per cell (or the one of a half cell), counter-clockwise about v x u. The
  // diagonal alternates from cell to cell (a checkerboard), so that its hinges see the twist
  // alone (hinges.cpp).
  for (int j = 0; j + 1 < nv; ++j)
    for (int i = 0; i + 1 < nu; ++i) {
      const std::uint8_t t = triangles_of(i, j);
      if (t == 0) continue;
      const std::int32_t p00 = id(i, j), p10 = id(i + 1, j), p01 = id(i, j + 1),
                         p11 = id(i + 1, j + 1);
      if ((i + j) % 2 == 0) {
        const std::int32_t d = diagonal[p00];  // spring p00-p11
        if (t & kFirstTriangle) {
          m.triangles.insert(m.triangles.end(), {p00, p01, p11});
          m.triangle_springs.insert(m.triangle_springs.end(), {vertical[p00], horizontal[p01], d});
        }
        if (t & kSecondTriangle) {
          m.triangles.insert(m.triangles.end(), {p00, p11, p10});
          m.triangle_springs.insert(m.triangle_springs.end(), {d, vertical[p10], horizontal[p00]});
        }
      } else {
        const std::int32_t d = crossing[p00];  // spring p10-p01
        if (t & kFirstTriangle) {
          m.triangles.insert(m.triangles.end(), {p00, p01, p10});
          m.triangle_springs.insert(m.triangle_springs.end(), {vertical[p00], d, horizontal[p00]});
        }
        if (t & kSecondTriangle) {
          m.triangles.insert(m.triangles.end(), {p10, p01, p11});
          m.triangle_springs.insert(m.triangle_springs.end(), {d, horizontal[p01], vertical[p10]});
        }
      }
    }
  if (c.shape != ClothShape::kRectangle) compact_grid(m, used);
  if (!springs) {
    // Only the cell diagonals (particles that differ in both row and column) get a hinge.
    auto grid_id = [&m](std::int32_t p) {
      return m.grid_index.empty() ? p : m.grid_index[std::size_t(p)];
    };
    detail::build_hinges(m, mat, c.u_axis, [nu, &grid_id](std::int32_t a, std::int32_t b) {
      const std::int32_t ga = grid_id(a), gb = grid_id(b);
      return (ga % nu != gb % nu && ga / nu != gb / nu) ? 0.5 : 0.0;
    });
  }
}

void build_mesh(const Settings& s, Model& m) {
  const ClothSettings& c = s.cloth;
  const MaterialSettings& mat = s.material;
  const detail::TriangleMesh mesh =
      detail::parse_obj(read_asset(s.base_dir, c.mesh, s.source), c.mesh);
  const std::size_t n = mesh.positions.size();
  resize_particles(m, n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 p = c.center + c.mesh_scale * mesh.positions[i];
    m.rest_x[i] = p.x();
    m.rest_y[i] = p.y();
    m.rest_z[i] = p.z();
    m.u[i] = mesh.u[i];
    m.v[i] = mesh.v[i];
  }
  m.triangles = mesh.triangles;
  const std::size_t tri_count = m.triangles.size() / 3;
  // edge (low, high) -> {adjacent triangle area sum, opposite vertices, triangle slots}
  struct EdgeInfo {
    double area = 0.0;
    std::vector<std::int32_t> opposite;
    std::vector<std::size_t> slots;
  };
  std::map<std::pair<std::int32_t, std::int32_t>, EdgeInfo> edges;
  auto pos = [&m](std::int32_t k) { return Vec3(m.rest_x[k], m.rest_y[k], m.rest_z[k]); };
  for (std::size_t t = 0; t < tri_count; ++t) {
    const std::int32_t* v = &m.triangles[3 * t];
    const double area = 0.5 * (pos(v[1]) - pos(v[0])).cross(pos(v[2]) - pos(v[0])).norm();
    if (!(area > 1e-14))
      throw Error(ErrorKind::kInput,
                  fmt::format("{}: triangle {} (vertices {}, {}, {}) has zero area", c.mesh, t,
                              v[0] + 1, v[1] + 1, v[2] + 1));
    for (int e = 0; e < 3; ++e) {
      m.area[v[e]] += area / 3.0;
      const std::int32_t a = v[e], b = v[(e + 1) % 3];
      EdgeInfo& info = edges[{std::min(a, b), std::max(a, b)}];
      info.area += area;
      info.opposite.push_back(v[(e + 2) % 3]);
      info.slots.push_back(3 * t + std::size_t(e));
    }
  }
  for (std::size_t i = 0; i < n; ++i)
    if (m.area[i] == 0.0)
      throw Error(ErrorKind::kInput,
                  fmt::format("{}: vertex {} is not used by any triangle", c.mesh, i + 1));
  m.triangle_springs.assign(m.triangles.size(), -1);
  for (const auto& [edge, info] : edges) {
    const double l = (pos(edge.first) - pos(edge.second)).norm();
    for (std::size_t slot : info.slots) m.triangle_springs[slot] = std::int32_t(m.springs.size());
    // k = S w / l with the strip width w = (adjacent area) / l.
    const Vec3 along = (pos(edge.first) - pos(edge.second)) / l;
    const double cos2 = std::pow(along.dot(c.u_axis), 2);
    add_spring(m, edge.first, edge.second, info.area / (l * l), SpringKind::kStructural,
               mat.stretch_warp * cos2 + mat.stretch_weft * (1.0 - cos2), mat.damping);
  }
  if (mat.bending == BendingModel::kDihedral) {
    detail::build_hinges(m, mat, c.u_axis, [](std::int32_t, std::int32_t) { return 1.0; });
    return;
  }
  // Bending springs across each interior edge, between the two opposite vertices.
  for (const auto& [edge, info] : edges) {
    if (info.opposite.size() != 2) continue;
    const double across = (pos(info.opposite[0]) - pos(info.opposite[1])).norm();
    if (across < 1e-12) continue;
    const double edge_length = (pos(edge.first) - pos(edge.second)).norm();
    add_spring(m, info.opposite[0], info.opposite[1], edge_length / across, SpringKind::kBending,
               mat.bend_spring, mat.damping);
  }
}

// A bending element half inside a clamp (one of its segments or triangles held still) bends
// only over its free half: the curvature it stands for is spread over half the length (angle
// spring) or over the free triangle's share (hinge), so its stiffness doubles, or scales by
// (A1 + A2) / A_free. Without this, a clamped strip's deflection is a left Riemann sum of the
// beam integral and sags too much by 2h/L (5% at 40 segments); with it, the trapezoidal rule,
// O(h^2). The factor of angle spring k for the held particles `held` (1 when not clamped):
double angle_clamp(const Model& m, const std::vector<std::uint8_t>& held, std::size_t k) {
  const bool first = held[m.angles.a[k]] && held[m.angles.b[k]];
  const bool second = held[m.angles.b[k]] && held[m.angles.c[k]];
  return first != second ? 2.0 : 1.0;
}

// The same for hinge k.
double hinge_clamp(const Model& m, const std::vector<std::uint8_t>& held, std::size_t k) {
  const Hinges& h = m.hinges;
  const bool edge = held[h.a[k]] && held[h.b[k]];
  const bool first = edge && held[h.c[k]], second = edge && held[h.d[k]];
  if (first == second) return 1.0;
  auto pos = [&m](std::int32_t i) { return Vec3(m.rest_x[i], m.rest_y[i], m.rest_z[i]); };
  const double a1 = (pos(h.c[k]) - pos(h.a[k])).cross(pos(h.c[k]) - pos(h.b[k])).norm();
  const double a2 = (pos(h.d[k]) - pos(h.b[k])).cross(pos(h.d[k]) - pos(h.a[k])).norm();
  return (a1 + a2) / (first ? a2 : a1);
}

std::vector<std::uint8_t> held_flags(std::size_t n, std::span<const std::int32_t> held) {
  std::vector<std::uint8_t> flags(n, 0);
  for (std::int32_t p : held) flags[std::size_t(p)] = 1;
  return flags;
}

// stiffness / f_was * f_now, written so that a first bake (f_was = 1) is one product.
void rescale(double& stiffness, double f_was, double f_now) {
  if (f_was == f_now) return;
  if (f_was != 1.0) stiffness /= f_was;
  if (f_now != 1.0) stiffness *= f_now;
}

}  // namespace

std::vector<std::int32_t> select_particles(const Model& model, const std::string& selector,
                                           const std::string& where) {
  const bool masked = !model.grid_index.empty();
  const std::size_t count =
      masked ? std::size_t(model.grid_nu) * std::size_t(model.grid_nv) : model.particle_count;
  detail::Selection s = detail::resolve_selector(selector, model.grid_nu, model.grid_nv, count);
  if (!s.error.empty()) throw Error(ErrorKind::kInput, fmt::format("{}: {}", where, s.error));
  if (masked && s.region == detail::Selection::Region::kNone) {
    // Grid positions -> the particles of a shaped grid (positions off the cloth drop out).
    std::vector<std::int32_t> of_grid(count, -1);
    for (std::size_t i = 0; i < model.particle_count; ++i)
      of_grid[std::size_t(model.grid_index[i])] = std::int32_t(i);
    std::vector<std::int32_t> kept;
    for (std::int32_t g : s.particles)
      if (of_grid[std::size_t(g)] >= 0) kept.push_back(of_grid[std::size_t(g)]);
    if (kept.empty())
      throw Error(ErrorKind::kInput,
                  fmt::format("{}: '{}' selects no particle of this {} cloth (its grid positions "
                              "lie outside the shape)",
                              where, selector, "shaped"));
    s.particles = std::move(kept);
  }
  if (s.region != detail::Selection::Region::kNone) {
    for (std::size_t i = 0; i < model.particle_count; ++i)
      if (s.contains(model.rest_x[i], model.rest_y[i], model.rest_z[i]))
        s.particles.push_back(std::int32_t(i));
    if (s.particles.empty())
      throw Error(ErrorKind::kInput,
                  fmt::format("{}: '{}' contains no particle of the cloth", where, selector));
  }
  return std::move(s.particles);
}

void rebake_clamps(Model& m, std::span<const std::int32_t> was, std::span<const std::int32_t> now) {
  const std::vector<std::uint8_t> held_was = held_flags(m.particle_count, was);
  const std::vector<std::uint8_t> held_now = held_flags(m.particle_count, now);
  for (std::size_t k = 0; k < m.angles.size(); ++k)
    rescale(m.angles.stiffness[k], angle_clamp(m, held_was, k), angle_clamp(m, held_now, k));
  for (std::size_t k = 0; k < m.hinges.size(); ++k)
    rescale(m.hinges.stiffness[k], hinge_clamp(m, held_was, k), hinge_clamp(m, held_now, k));
}

Model build_model(const Settings& s, Kinematics* kinematics) {
  Model m;
  if (s.cloth.is_grid())
    build_grid(s, m);
  else
    build_mesh(s, m);
  m.total_mass = 0.0;
  for (std::size_t i = 0; i < m.particle_count; ++i) {
    m.mass[i] = s.material.density * m.area[i];
    m.total_mass += m.mass[i];
  }
  Kinematics scene = build_kinematics(s, m);
  rebake_clamps(m, {}, scene.pinned);
  if (kinematics) *kinematics = std::move(scene);
  return m;
}

State State::from_model(const Model& m) {
  State s;
  s.x = m.rest_x;
  s.y = m.rest_y;
  s.z = m.rest_z;
  s.vx.assign(m.particle_count, 0.0);
  s.vy.assign(m.particle_count, 0.0);
  s.vz.assign(m.particle_count, 0.0);
  s.inv_mass.resize(m.particle_count);
  for (std::size_t i = 0; i < m.particle_count; ++i) s.inv_mass[i] = 1.0 / m.mass[i];
  s.broken.assign(m.springs.size(), 0);
  s.stiffness = m.springs.stiffness;
  s.damping = m.springs.damping;
  return s;
}

}  // namespace drape
