// Kinematic control: the scene's pins and motions resolved on the model's particles, and the
// record's small queries (see include/drape/kinematics.h).
#include <drape/kinematics.h>
#include <drape/model.h>

#include <fmt/format.h>
#include <algorithm>

namespace drape {

namespace {

std::vector<std::int32_t> select_all(const Model& m, const std::vector<std::string>& selectors,
                                     const std::string& where) {
  std::vector<std::int32_t> out;
  for (const std::string& sel : selectors) {
    const auto part = select_particles(m, sel, where);
    out.insert(out.end(), part.begin(), part.end());
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace

bool Kinematics::is_pinned(std::int32_t particle) const {
  return std::binary_search(pinned.begin(), pinned.end(), particle);
}

std::vector<std::int32_t> Kinematics::anchors() const {
  std::vector<std::int32_t> out = pinned;
  for (const Motion& motion : motions)
    out.insert(out.end(), motion.particles.begin(), motion.particles.end());
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

void Kinematics::add_copy(std::int32_t from, std::int32_t copy) {
  if (is_pinned(from)) pinned.push_back(copy);  // the copy is numbered last: still sorted
  for (Motion& motion : motions)
    if (std::find(motion.particles.begin(), motion.particles.end(), from) != motion.particles.end())
      motion.particles.push_back(copy);
}

Kinematics build_kinematics(const Settings& s, const Model& m) {
  Kinematics k;
  for (std::size_t i = 0; i < s.pins.size(); ++i) {
    const auto p = select_all(m, s.pins[i].select, fmt::format("{}: pin[{}].select", s.source, i));
    k.pinned.insert(k.pinned.end(), p.begin(), p.end());
  }
  std::sort(k.pinned.begin(), k.pinned.end());
  k.pinned.erase(std::unique(k.pinned.begin(), k.pinned.end()), k.pinned.end());
  for (std::size_t i = 0; i < s.motions.size(); ++i) {
    const MotionSettings& ms = s.motions[i];
    k.motions.push_back(
        {select_all(m, ms.select, fmt::format("{}: motion[{}].select", s.source, i)),
         ms.speed * ms.direction, ms.start, ms.end, ms.angular_velocity, ms.pivot});
  }
  return k;
}

}  // namespace drape
