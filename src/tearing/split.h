// Cutting the cloth for real: mesh edges are cut, vertices whose triangle fan falls apart are
// duplicated (their mass shared between the copies by area), and every element (spring, angle
// spring, hinge) is re-attached to the side it lies on, shared between both sides when it runs
// along the cut, or broken when it spans it.
//
// Each element has a support: the triangles it stands on (those holding two of its particles,
// or for a two-particle element whose ends share no triangle, the pairs of neighbouring
// triangles that hold one end each). After a cut, the support's triangles are grouped by the
// edges still uncut between them. One group: the element moves to the copies of its particles in
// that group. Several groups: each group that holds all the element's particles keeps a copy of
// the element with the stiffness scaled by the group's share of the support's area (a spring
// along the cut: each side keeps its half strip); if none does, the element spans the cut and
// breaks. The triangle mesh stays a manifold with boundary: a vertex gets one copy per fan group.
#pragma once

#include <drape/frame_data.h>
#include <drape/model.h>
#include <drape/state.h>

#include <cstdint>
#include <vector>

namespace drape::detail {

using TearRecord = TearEvent;

// The slot after `slot` in its triangle: edge slot 3t+e runs from corner e to this one's corner.
inline std::size_t next_slot(std::size_t slot) {
  return slot - slot % 3 + (slot % 3 + 1) % 3;
}

// Connected pieces of the cloth: particles joined by a triangle or by an element that holds.
// Fills each particle's piece, numbered in the order of the pieces' lowest particles; returns
// the count.
std::size_t count_pieces(const Model& model, const State& state, std::vector<std::int32_t>& of);

class Splitter {
 public:
  explicit Splitter(const Model& model);

  // Triangle slot 3 t + e is the edge from triangles[3t+e] to triangles[3t+(e+1)%3]; its twin
  // is the same edge in the neighbouring triangle, -1 on the border or once cut.
  std::int32_t twin(std::size_t slot) const { return cut_[slot] ? -1 : twin_[slot]; }
  bool is_cut(std::size_t slot) const { return cut_[slot] != 0; }
  // Whether a crack may grow from particle p: it lies on the cloth's border as baked, or it is a
  // crack's tip (a cut edge ends there but its fan is still whole). A crack's faces may not
  // start new cracks, or a tip would send a second crack beside the first.
  bool may_grow(std::int32_t p) const {
    const std::int32_t o = origin_[std::size_t(p)];
    return border_[std::size_t(o)] || (touched_[std::size_t(p)] && !split_[std::size_t(o)]);
  }
  // Whether particle p lies on the cloth's border as baked (and is no crack tip).
  bool on_cloth_border(std::int32_t p) const {
    return border_[std::size_t(origin_[std::size_t(p)])] != 0;
  }
  // The triangles around particle p now, and a triangle's rest area.
  const std::vector<std::int32_t>& fan(std::int32_t p) const { return fan_[std::size_t(p)]; }
  double rest_area(std::int32_t t) const { return area_[std::size_t(t)]; }
  // The particle a split particle came from (itself for an original one).
  std::int32_t origin(std::int32_t p) const { return origin_[std::size_t(p)]; }

  // Cuts the given interior slots (each with its twin) and splits the mesh there; a slot on the
  // border or already cut is skipped. Appends one record per slot cut, with the caller's time,
  // frame and load (0 where `loads` is empty), the force that load gives over the edge's rest
  // length, and the pieces on each side. Returns true if particles or elements changed, so that
  // solvers must re-bake. The copies of a split particle take its pins and motions.
  bool cut(Model& model, State& state, Kinematics& kinematics,
           const std::vector<std::int32_t>& slots, const std::vector<double>& loads, double time,
           int frame, std::vector<TearRecord>& log);

  // The interior uncut edges that follow the segment from -> to: the cheapest path on the mesh
  // between the particles nearest to each end (at rest if `at_rest`, else where they are now),
  // an edge costing its length plus 4 times its midpoint's distance from the segment.
  std::vector<std::int32_t> path(const Model& model, const State& state, const Vec3& from,
                                 const Vec3& to, bool at_rest) const;

 private:
  // The elements a cut re-attaches, in the order it settles them.
  enum class Kind : std::uint8_t { kSpring, kAngleSpring, kHinge };
  struct Ref {
    Kind kind;
    std::int32_t index;
    bool operator<(const Ref& o) const { return kind != o.kind ? kind < o.kind : index < o.index; }
    bool operator==(const Ref& o) const { return kind == o.kind && index == o.index; }
  };
  struct Side;  // one connected group of an element's support after a cut (split.cpp)
  static int arity(Kind kind) {
    return kind == Kind::kSpring ? 2 : kind == Kind::kAngleSpring ? 3 : 4;
  }
  static std::int32_t* particles(Model& m, Ref r, int j);
  static std::int32_t particle(const Model& m, Ref r, int j);
  void support_of(const Model& m, Ref r, std::vector<std::int32_t>& out) const;
  void add_support(Ref r, std::vector<std::int32_t> triangles);
  void split_vertex(Model& m, State& s, Kinematics& kin, std::int32_t v,
                    std::vector<std::uint8_t>& dirty);
  void settle_element(Model& m, State& s, Ref r);
  std::vector<Side> group_support(const std::vector<std::int32_t>& support, double& total) const;
  void find_copies(const Model& m, Ref r, Side& side) const;
  void share_element(Model& m, State& s, Ref r, const std::vector<const Side*>& kept, double total);
  static bool alive(const Model& m, const State& s, Ref r);
  static void break_element(Model& m, State& s, Ref r);
  static Ref copy_element(Model& m, State& s, Ref r);
  static void place(Model& m, Ref r, const Side& side);

  std::vector<std::int32_t> twin_;              // per slot, at bake
  std::vector<std::uint8_t> cut_;               // per slot
  std::vector<double> area_;                    // per triangle, rest area
  std::vector<std::int32_t> origin_;            // per particle
  std::vector<std::uint8_t> border_;            // per original particle: on the border as baked
  std::vector<std::uint8_t> split_;             // per original particle: has copies
  std::vector<std::uint8_t> touched_;           // per particle: a cut edge ends there
  std::vector<std::vector<std::int32_t>> fan_;  // per particle: its triangles now
  std::vector<std::vector<std::int32_t>> support_[3];  // per element of each Kind
  std::vector<std::vector<Ref>> users_;                // per triangle: elements it supports
};

}  // namespace drape::detail
