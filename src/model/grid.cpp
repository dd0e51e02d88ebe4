// The grid bake: a nu x nv grid of particles cut to the cloth's shape (a rectangle, a disk or a
// polygon), then its lumped areas, springs, angle springs, triangles and twist hinges, one pass
// each. The stiffness of each element follows the mapping at the top of model.cpp.
#include "model/bake.h"
#include "model/hinges.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <utility>
#include <vector>

namespace drape::detail {

namespace {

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
// the cell in the order add_triangles emits them. The cell diagonal alternates (a checkerboard):
// cells with i + j even are cut along (i, j)-(i+1, j+1), the others along (i+1, j)-(i, j+1).
enum class CellPart : std::uint8_t { kNone = 0, kFirst = 1, kSecond = 2, kWhole = 3 };

constexpr CellPart operator|(CellPart a, CellPart b) {
  return CellPart(std::uint8_t(a) | std::uint8_t(b));
}

// Whether the cloth part t of a cell holds the triangle `part`.
constexpr bool holds(CellPart t, CellPart part) {
  return (std::uint8_t(t) & std::uint8_t(part)) != 0;
}

// Which triangles of a grid are cloth: all of them for a rectangle; for a disk the cells whose
// centre lies inside the ellipse inscribed in the sheet (a circle for a square sheet); for a
// polygon the cells whose centre lies inside it (the border follows the cells: a staircase), and
// of the cells whose centre lies on its border, the triangle whose centroid is inside. So a side
// that runs through cell corners along the cell diagonals (at 45 degrees on a square grid, on
// every second diagonal line of corners) is cut straight along them.
std::vector<CellPart> grid_cells(const ClothSettings& c) {
  const int nu = c.nu, nv = c.nv;
  std::vector<CellPart> kept(std::size_t(nu - 1) * std::size_t(nv - 1), CellPart::kWhole);
  if (c.shape == ClothShape::kRectangle) return kept;
  const double du = c.width / (nu - 1), dv = c.height / (nv - 1);
  const double on_border = 1e-6 * std::min(du, dv);
  auto inside = [&c](double u, double v) { return inside_polygon(c.outline, u, v); };
  for (int j = 0; j + 1 < nv; ++j)
    for (int i = 0; i + 1 < nu; ++i) {
      CellPart& cell = kept[std::size_t(j) * std::size_t(nu - 1) + std::size_t(i)];
      if (c.shape == ClothShape::kDisk) {
        const double x = (2.0 * i + 1.0) / (nu - 1) - 1.0, y = (2.0 * j + 1.0) / (nv - 1) - 1.0;
        cell = x * x + y * y <= 1.0 ? CellPart::kWhole : CellPart::kNone;
        continue;
      }
      // Sheet coordinates of a point at (a, b) cells from the cell's corner (i, j).
      auto at = [&](double a, double b) {
        return std::array<double, 2>{(i + a) * du - 0.5 * c.width, (j + b) * dv - 0.5 * c.height};
      };
      const auto centre = at(0.5, 0.5);
      if (distance_to_polygon(c.outline, centre[0], centre[1]) > on_border) {
        cell = inside(centre[0], centre[1]) ? CellPart::kWhole : CellPart::kNone;
        continue;
      }
      const bool even = (i + j) % 2 == 0;
      const auto first = even ? at(1.0 / 3.0, 2.0 / 3.0) : at(1.0 / 3.0, 1.0 / 3.0);
      const auto second = even ? at(2.0 / 3.0, 1.0 / 3.0) : at(2.0 / 3.0, 2.0 / 3.0);
      cell = CellPart::kNone;
      for (const auto& [point, part] :
           {std::pair{first, CellPart::kFirst}, {second, CellPart::kSecond}})
        if (distance_to_polygon(c.outline, point[0], point[1]) > on_border &&
            inside(point[0], point[1]))
          cell = cell | part;
    }
  return kept;
}

enum class Side { kLeft, kBottom, kRight, kTop };

// The grid's spacing and which triangles of each cell are cloth.
struct Grid {
  explicit Grid(const ClothSettings& c)
      : nu(c.nu), nv(c.nv), dx(c.width / (nu - 1)), dy(c.height / (nv - 1)), kept(grid_cells(c)) {}

  std::int32_t id(int i, int j) const { return std::int32_t(j * nu + i); }
  // The triangles of cell (i, j) that are cloth, kNone off the grid.
  CellPart triangles_of(int i, int j) const {
    if (i < 0 || j < 0 || i + 1 >= nu || j + 1 >= nv) return CellPart::kNone;
    return kept[std::size_t(j) * std::size_t(nu - 1) + std::size_t(i)];
  }
  bool cell(int i, int j) const { return triangles_of(i, j) != CellPart::kNone; }
  // Whether the cloth triangles of cell (i, j) contain the given side. With i + j even the first
  // triangle is (00, 01, 11): the left and top sides; the second (00, 11, 10): right and bottom.
  // With i + j odd the first is (00, 01, 10): left and bottom; the second (10, 01, 11): top and
  // right.
  bool has_side(int i, int j, Side side) const {
    const CellPart t = triangles_of(i, j);
    if (t == CellPart::kWhole || t == CellPart::kNone) return t != CellPart::kNone;
    const bool even = (i + j) % 2 == 0, first = t == CellPart::kFirst;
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
  }
  // The corner of a half cell that its triangle leaves out (-1 for a whole cell).
  std::int32_t missing_corner(int i, int j) const {
    const CellPart t = triangles_of(i, j);
    if (t == CellPart::kWhole) return std::int32_t(-1);
    const bool even = (i + j) % 2 == 0, first = t == CellPart::kFirst;
    return even ? (first ? id(i + 1, j) : id(i, j + 1)) : (first ? id(i + 1, j + 1) : id(i, j));
  }
  // Whether corner (i, j) is a corner of a cell off the cloth (on a disk: moved onto it).
  bool on_outline(int i, int j) const {
    return !cell(i - 1, j - 1) || !cell(i, j - 1) || !cell(i - 1, j) || !cell(i, j);
  }

  int nu, nv;
  double dx, dy;               // m, the spacing along u and along v
  std::vector<CellPart> kept;  // per cell, j * (nu - 1) + i: its triangles that are cloth
};

// The springs from each grid position (-1 where there is none), which the triangles name as
// their edges, and the strip width of its row and column springs, which the bending shares.
struct GridSprings {
  explicit GridSprings(std::size_t n)
      : row_width(n, 0.0),
        col_width(n, 0.0),
        horizontal(n, -1),
        vertical(n, -1),
        diagonal(n, -1),
        crossing(n, -1) {}

  std::vector<double> row_width, col_width;        // m, of (i, j)-(i+1, j) and (i, j)-(i, j+1)
  std::vector<std::int32_t> horizontal, vertical;  // (i, j)-(i+1, j) and (i, j)-(i, j+1)
  std::vector<std::int32_t> diagonal, crossing;    // (i, j)-(i+1, j+1) and (i+1, j)-(i, j+1)
};

// Every grid position, on or off the cloth, so that particle j * nu + i is position (i, j);
// compact_grid drops the unused ones at the end.
void place_particles(const ClothSettings& c, const Grid& g, Model& m) {
  for (int j = 0; j < g.nv; ++j)
    for (int i = 0; i < g.nu; ++i) {
      const Vec3 p =
          c.center + (i * g.dx - 0.5 * c.width) * c.u_axis + (j * g.dy - 0.5 * c.height) * c.v_axis;
      const std::int32_t k = g.id(i, j);
      m.rest_x[k] = p.x();
      m.rest_y[k] = p.y();
      m.rest_z[k] = p.z();
      m.u[k] = double(i) / (g.nu - 1);
      m.v[k] = 1.0 - double(j) / (g.nv - 1);
    }
}

// The grid positions that some cloth triangle uses.
std::vector<std::uint8_t> used_particles(const Grid& g) {
  std::vector<std::uint8_t> used(std::size_t(g.nu) * std::size_t(g.nv), 0);
  for (int j = 0; j + 1 < g.nv; ++j)
    for (int i = 0; i + 1 < g.nu; ++i)
      if (g.cell(i, j))
        for (std::int32_t k : {g.id(i, j), g.id(i + 1, j), g.id(i, j + 1), g.id(i + 1, j + 1)})
          if (k != g.missing_corner(i, j)) used[std::size_t(k)] = 1;
  return used;
}

// Moves the particles on the border of a disk-shaped grid radially onto the ellipse, so that
// the outline is smooth and the specimen has its nominal size at any resolution.
void snap_to_outline(const ClothSettings& c, const Grid& g, Model& m) {
  const int nu = c.nu, nv = c.nv;
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const int around = int(g.cell(i - 1, j - 1)) + int(g.cell(i, j - 1)) + int(g.cell(i - 1, j)) +
                         int(g.cell(i, j));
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

// Each whole cell's area goes a quarter to each corner: the average of its two triangulations,
// so the lumped masses are symmetric (corners 1/4, edges 1/2, interior 1 cell). A half cell's
// triangle gives a third of its area to each of its corners.
void lump_areas(const Grid& g, Model& m) {
  auto rest = [&m](std::int32_t k) { return Vec3(m.rest_x[k], m.rest_y[k], m.rest_z[k]); };
  for (int j = 0; j + 1 < g.nv; ++j)
    for (int i = 0; i + 1 < g.nu; ++i) {
      if (!g.cell(i, j)) continue;
      const std::int32_t q[4] = {g.id(i, j), g.id(i + 1, j), g.id(i + 1, j + 1), g.id(i, j + 1)};
      const double area = 0.5 * (rest(q[2]) - rest(q[0])).cross(rest(q[3]) - rest(q[1])).norm();
      if (g.triangles_of(i, j) == CellPart::kWhole) {
        for (std::int32_t k : q) m.area[k] += 0.25 * area;
        continue;
      }
      for (std::int32_t k : q)
        if (k != g.missing_corner(i, j)) m.area[k] += area / 6.0;
    }
}

// A row spring stands for half of each cloth cell beside it (dy/2 above, dy/2 below), so the
// border of the sheet, straight or not, carries half a strip; likewise for columns. A half cell
// counts for the sides of its triangle: a right triangle with legs dx, dy under a strain e along
// its dx leg stores 1/2 S e^2 (dx dy / 2), which a spring of width dy/2 along that leg stores
// too.
void add_stretch_springs(const Grid& g, const MaterialSettings& mat, GridSprings& out, Model& m) {
  for (int j = 0; j < g.nv; ++j)
    for (int i = 0; i + 1 < g.nu; ++i) {
      const double w =
          0.5 * g.dy *
          (double(g.has_side(i, j - 1, Side::kTop)) + double(g.has_side(i, j, Side::kBottom)));
      if (w == 0.0) continue;
      out.row_width[g.id(i, j)] = w;
      out.horizontal[g.id(i, j)] = std::int32_t(m.springs.size());
      add_spring(m, g.id(i, j), g.id(i + 1, j), w / g.dx, SpringKind::kStructural, mat.stretch_warp,
                 mat.damping);
    }
  for (int j = 0; j + 1 < g.nv; ++j)
    for (int i = 0; i < g.nu; ++i) {
      const double w =
          0.5 * g.dx *
          (double(g.has_side(i - 1, j, Side::kRight)) + double(g.has_side(i, j, Side::kLeft)));
      if (w == 0.0) continue;
      out.col_width[g.id(i, j)] = w;
      out.vertical[g.id(i, j)] = std::int32_t(m.springs.size());
      add_spring(m, g.id(i, j), g.id(i, j + 1), w / g.dy, SpringKind::kStructural, mat.stretch_weft,
                 mat.damping);
    }
}

// Shear (see the top of model.cpp). Crossed: both diagonals of a whole cell, each with
// k = G (dx^2 + dy^2) / (2 dx dy). Shared: only the diagonal its triangles share, with twice
// that; but the cells of a disk's border, whose corners were moved onto the outline, keep both:
// they are general quadrilaterals, some with a nearly flat triangle whose apex one diagonal
// alone leaves floppy (the hem then never came to rest). A half cell has only the diagonal it is
// cut along, with the crossed k: its triangle's half of the cell's shear.
void add_shear_springs(const ClothSettings& c, const Grid& g, const MaterialSettings& mat,
                       GridSprings& out, Model& m) {
  const double crossed_share = (g.dx * g.dx + g.dy * g.dy) / (2.0 * g.dx * g.dy);
  for (int j = 0; j + 1 < g.nv; ++j)
    for (int i = 0; i + 1 < g.nu; ++i) {
      if (!g.cell(i, j)) continue;
      const bool whole = g.triangles_of(i, j) == CellPart::kWhole, even = (i + j) % 2 == 0;
      const bool crossed = whole && (!c.shared_diagonals ||
                                     (c.shape == ClothShape::kDisk &&
                                      (g.on_outline(i, j) || g.on_outline(i + 1, j) ||
                                       g.on_outline(i, j + 1) || g.on_outline(i + 1, j + 1))));
      const double share = whole && !crossed ? 2.0 * crossed_share : crossed_share;
      if (even || crossed) {
        out.diagonal[g.id(i, j)] = std::int32_t(m.springs.size());
        add_spring(m, g.id(i, j), g.id(i + 1, j + 1), share, SpringKind::kShear, mat.shear,
                   mat.damping);
      }
      if (!even || crossed) {
        out.crossing[g.id(i, j)] = std::int32_t(m.springs.size());
        add_spring(m, g.id(i + 1, j), g.id(i, j + 1), share, SpringKind::kShear, mat.shear,
                   mat.damping);
      }
    }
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

// Bending along rows and columns, where two consecutive segments exist: the report's skip-one
// springs (k = bend w / 2h) or angle springs (k = B w / h, see the top of model.cpp), w the mean
// of the two segments' strips.
void add_bending(const Grid& g, const MaterialSettings& mat, const GridSprings& in, Model& m) {
  const bool springs = mat.bending == BendingModel::kSprings;
  for (int j = 0; j < g.nv; ++j)
    for (int i = 1; i + 1 < g.nu; ++i) {
      const double w = 0.5 * (in.row_width[g.id(i - 1, j)] + in.row_width[g.id(i, j)]);
      if (in.row_width[g.id(i - 1, j)] == 0.0 || in.row_width[g.id(i, j)] == 0.0) continue;
      if (springs)
        add_spring(m, g.id(i - 1, j), g.id(i + 1, j), w / (2 * g.dx), SpringKind::kBending,
                   mat.bend_spring, mat.damping);
      else
        add_angle_spring(m, g.id(i - 1, j), g.id(i, j), g.id(i + 1, j), mat.bend_warp * w / g.dx);
    }
  for (int j = 1; j + 1 < g.nv; ++j)
    for (int i = 0; i < g.nu; ++i) {
      const double w = 0.5 * (in.col_width[g.id(i, j - 1)] + in.col_width[g.id(i, j)]);
      if (in.col_width[g.id(i, j - 1)] == 0.0 || in.col_width[g.id(i, j)] == 0.0) continue;
      if (springs)
        add_spring(m, g.id(i, j - 1), g.id(i, j + 1), w / (2 * g.dy), SpringKind::kBending,
                   mat.bend_spring, mat.damping);
      else
        add_angle_spring(m, g.id(i, j - 1), g.id(i, j), g.id(i, j + 1), mat.bend_weft * w / g.dy);
    }
}

// Two triangles per cell (or the one of a half cell), counter-clockwise about v x u, each with
// the springs along its edges. The diagonal alternates from cell to cell (a checkerboard), so
// that its hinges see the twist alone (hinges.cpp).
void add_triangles(const Grid& g, const GridSprings& in, Model& m) {
  auto add = [&m](std::initializer_list<std::int32_t> corners,
                  std::initializer_list<std::int32_t> edges) {
    m.triangles.insert(m.triangles.end(), corners);
    m.triangle_springs.insert(m.triangle_springs.end(), edges);
  };
  for (int j = 0; j + 1 < g.nv; ++j)
    for (int i = 0; i + 1 < g.nu; ++i) {
      const CellPart t = g.triangles_of(i, j);
      if (t == CellPart::kNone) continue;
      const std::int32_t p00 = g.id(i, j), p10 = g.id(i + 1, j), p01 = g.id(i, j + 1),
                         p11 = g.id(i + 1, j + 1);
      if ((i + j) % 2 == 0) {
        const std::int32_t d = in.diagonal[p00];  // spring p00-p11
        if (holds(t, CellPart::kFirst))
          add({p00, p01, p11}, {in.vertical[p00], in.horizontal[p01], d});
        if (holds(t, CellPart::kSecond))
          add({p00, p11, p10}, {d, in.vertical[p10], in.horizontal[p00]});
      } else {
        const std::int32_t d = in.crossing[p00];  // spring p10-p01
        if (holds(t, CellPart::kFirst))
          add({p00, p01, p10}, {in.vertical[p00], d, in.horizontal[p00]});
        if (holds(t, CellPart::kSecond))
          add({p10, p01, p11}, {d, in.horizontal[p01], in.vertical[p10]});
      }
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

// The twist that rows and columns do not see: a hinge on each cell diagonal (the particles that
// differ in both row and column), at half the stiffness (hinges.cpp).
void add_twist_hinges(const ClothSettings& c, const MaterialSettings& mat, Model& m) {
  const int nu = c.nu;
  auto grid_id = [&m](std::int32_t p) {
    return m.grid_index.empty() ? p : m.grid_index[std::size_t(p)];
  };
  build_hinges(m, mat, c.u_axis, [nu, &grid_id](std::int32_t a, std::int32_t b) {
    const std::int32_t ga = grid_id(a), gb = grid_id(b);
    return (ga % nu != gb % nu && ga / nu != gb / nu) ? 0.5 : 0.0;
  });
}

}  // namespace

void build_grid(const Settings& s, Model& m) {
  const ClothSettings& c = s.cloth;
  const MaterialSettings& mat = s.material;
  const Grid g(c);
  m.grid_nu = g.nu;
  m.grid_nv = g.nv;
  resize_particles(m, std::size_t(g.nu) * std::size_t(g.nv));
  place_particles(c, g, m);
  const std::vector<std::uint8_t> used = used_particles(g);
  if (c.shape == ClothShape::kDisk) snap_to_outline(c, g, m);
  lump_areas(g, m);
  GridSprings springs(m.particle_count);
  add_stretch_springs(g, mat, springs, m);
  add_shear_springs(c, g, mat, springs, m);
  add_bending(g, mat, springs, m);
  add_triangles(g, springs, m);
  if (c.shape != ClothShape::kRectangle) compact_grid(m, used);
  if (mat.bending != BendingModel::kSprings) add_twist_hinges(c, mat, m);
}

}  // namespace drape::detail
