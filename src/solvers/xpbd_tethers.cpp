// The tethers of the XPBD solver (solvers/xpbd.cpp), built at each re-bake.
#include "solvers/xpbd.h"

#include <cmath>
#include <limits>
#include <queue>

namespace drape {

// Long-range attachments (Kim, Chentanez & Mueller 2012): each particle is tied to the pinned
// or scripted particles (to all of them when there are at most kMaxAnchors, else to the nearest
// along the cloth) and may be no farther from each than their distance at rest. On a whole
// rectangular sheet (flat and convex) that distance is the straight one; on a shaped or mesh
// cloth it is the shortest path along the structural and shear springs, longer than the true
// geodesic (so the tether is slack, never too tight). Two pins as far apart as the cloth between
// them is long then hold that edge straight, which no number of sweeps can do.
template <class Real>
void Xpbd<Real>::build_tethers(const Model& m, const Kinematics& kinematics,
                               const StepContext& ctx) {
  constexpr std::size_t kMaxAnchors = 8;
  tether_begin_.clear(), tether_particle_.clear(), tether_anchor_.clear(), tether_length_.clear();
  if (!tethers_) return;
  const std::size_t n = m.particle_count;
  const std::vector<std::int32_t> anchors = kinematics.anchors();
  if (anchors.empty()) return;
  // Shortest paths along the springs from a set of sources: distance and nearest source.
  const auto dijkstra = [&](const std::vector<std::int32_t>& sources, std::vector<double>& dist,
                            std::vector<std::int32_t>& source) {
    dist.assign(n, std::numeric_limits<double>::infinity());
    source.assign(n, -1);
    using Entry = std::pair<double, std::int32_t>;
    std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
    for (std::int32_t p : sources) {
      dist[std::size_t(p)] = 0.0, source[std::size_t(p)] = p;
      queue.emplace(0.0, p);
    }
    while (!queue.empty()) {
      const auto [d, i] = queue.top();
      queue.pop();
      if (d > dist[std::size_t(i)]) continue;
      for (std::int32_t k = ctx.adjacency_offset[std::size_t(i)];
           k < ctx.adjacency_offset[std::size_t(i) + 1]; ++k) {
        const auto e = std::size_t(ctx.adjacency[std::size_t(k)] >> 1);
        if (m.springs.kind[e] == SpringKind::kBending) continue;
        const std::int32_t j = m.springs.a[e] == i ? m.springs.b[e] : m.springs.a[e];
        const double dj = d + m.springs.rest[e];
        if (dj < dist[std::size_t(j)]) {
          dist[std::size_t(j)] = dj, source[std::size_t(j)] = source[std::size_t(i)];
          queue.emplace(dj, j);
        }
      }
    }
  };
  // Per particle, its anchors and the rest distance to each (inf: not connected).
  const bool all = anchors.size() <= kMaxAnchors;
  const std::size_t per = all ? anchors.size() : 1;
  std::vector<std::int32_t> anchor(n * per, -1);
  std::vector<double> length(n * per, std::numeric_limits<double>::infinity());
  std::vector<double> dist;
  std::vector<std::int32_t> source;
  for (std::size_t a = 0; a < per; ++a) {
    dijkstra(all ? std::vector<std::int32_t>{anchors[a]} : anchors, dist, source);
    for (std::size_t i = 0; i < n; ++i)
      anchor[i * per + a] = source[i], length[i * per + a] = dist[i];
  }
  const bool convex = m.grid_nu > 0 && m.grid_index.empty();
  std::vector<std::uint8_t> is_anchor(n, 0);
  for (std::int32_t p : anchors) is_anchor[std::size_t(p)] = 1;
  for (std::size_t i = 0; i < n; ++i) {
    if (is_anchor[i]) continue;
    bool first = true;
    for (std::size_t a = 0; a < per; ++a) {
      const std::int32_t p = anchor[i * per + a];
      if (p < 0) continue;
      const auto q = std::size_t(p);
      const double straight = std::hypot(m.rest_x[i] - m.rest_x[q], m.rest_y[i] - m.rest_y[q],
                                         m.rest_z[i] - m.rest_z[q]);
      if (first) {
        tether_begin_.push_back(std::int32_t(tether_anchor_.size()));
        tether_particle_.push_back(std::int32_t(i));
        first = false;
      }
      tether_anchor_.push_back(p);
      tether_length_.push_back(Real(convex ? straight : length[i * per + a]));
    }
  }
  tether_begin_.push_back(std::int32_t(tether_anchor_.size()));
}

template void Xpbd<float>::build_tethers(const Model&, const Kinematics&, const StepContext&);
template void Xpbd<double>::build_tethers(const Model&, const Kinematics&, const StepContext&);

}  // namespace drape
