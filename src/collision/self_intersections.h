// The exact count of triangle pairs that intersect, for the statistics, and the spatial hash it
// finds its candidate pairs with.
#pragma once

#include <drape/model.h>
#include <drape/state.h>

#include "collision/self_geometry.h"

#include <cstdint>
#include <vector>

namespace drape::detail {

// A uniform grid of cells hashed into a fixed table (Teschner et al. 2003, "Optimized spatial
// hashing for collision detection of deformable objects"): each item is entered in the cell of
// its box's low corner, cells being as large as the largest box. Rebuilt in place: no
// allocation once the table has grown.
class SpatialHash {
 public:
  void build(const std::vector<Box>& boxes, double cell);
  // Items whose box may hold point p (the caller tests the box).
  template <class F>
  void for_each_at(const Vec3& p, F f) const;
  // Items whose box may overlap `box` (the caller tests the boxes).
  template <class F>
  void for_each_near(const Box& box, F f) const;
  // Every unordered pair of overlapping boxes once (i < j), for i in [begin, end).
  template <class F>
  void for_each_overlap(const std::vector<Box>& boxes, std::size_t begin, std::size_t end,
                        F f) const;

 private:
  struct Cell {
    std::int64_t key;
    std::int32_t item;
  };
  std::int64_t cell_of(double x) const;
  std::int64_t key(const Vec3& p) const;
  std::int64_t key(std::int64_t i, std::int64_t j, std::int64_t k) const;
  std::size_t bucket(std::int64_t key) const;
  double inv_cell_ = 1.0;
  std::vector<std::int32_t> start_;  // per bucket, into entries_
  std::vector<Cell> entries_, sorted_;
  std::vector<std::int32_t> fill_, next_;
};

// Triangle pairs that share no vertex and intersect (an edge of one crosses the other), by
// orientation tests on the positions.
std::size_t count_self_intersections(const Model& model, const State& state);

}  // namespace drape::detail
