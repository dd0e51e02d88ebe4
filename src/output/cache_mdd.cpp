// MDD point cache (LightWave's, read by Blender's Mesh Cache modifier, MOD_meshcache_mdd.cc):
// big-endian int32 frame count and point count, float32 time (s) of each frame, then float32
// x y z per point per frame.
#include "output/cache_spool.h"

#include <bit>
#include <cstring>

namespace drape::detail {

namespace {

std::uint32_t big_endian(std::uint32_t v) {
  if constexpr (std::endian::native == std::endian::little)
    v = (v >> 24) | ((v >> 8) & 0xff00u) | ((v << 8) & 0xff0000u) | (v << 24);
  return v;
}

void put_floats(std::FILE* f, const float* p, std::size_t n, std::vector<std::uint32_t>& out) {
  out.resize(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = big_endian(std::bit_cast<std::uint32_t>(p[i]));
  std::fwrite(out.data(), 4, n, f);
}

}  // namespace

void write_mdd(std::FILE* f, CacheSpool& spool) {
  const std::uint32_t head[2] = {big_endian(std::uint32_t(spool.frames())),
                                 big_endian(std::uint32_t(spool.vertices()))};
  std::fwrite(head, 4, 2, f);
  std::vector<float> times;
  for (double t : spool.times()) times.push_back(float(t));
  std::vector<std::uint32_t> swapped;
  put_floats(f, times.data(), times.size(), swapped);
  std::vector<float> cloth, colliders;
  spool.rewind();
  for (int i = 0; i < spool.frames(); ++i) {
    spool.next(cloth, colliders);
    put_floats(f, cloth.data(), cloth.size(), swapped);
  }
}

}  // namespace drape::detail
