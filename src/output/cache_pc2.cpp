// PC2 point cache (3ds Max's format, read by Blender's Mesh Cache modifier,
// MOD_meshcache_pc2.cc): a 32-byte little-endian header "POINTCACHE2\0", version 1, point
// count, start frame, sample rate (frames per sample), sample count; then float32 x y z per
// point per sample.
#include "output/cache_spool.h"

#include <bit>
#include <cstring>

namespace drape::detail {

static_assert(std::endian::native == std::endian::little, "PC2 is little-endian");

void write_pc2(std::FILE* f, CacheSpool& spool) {
  char header[32] = "POINTCACHE2";  // 12 bytes with its terminating zero
  const std::int32_t version = 1, points = std::int32_t(spool.vertices()), samples = spool.frames();
  // The sample rate is in the run's frames: a sample every output.every frames.
  const float start = 0.0f, rate = float(spool.every());
  std::memcpy(header + 12, &version, 4);
  std::memcpy(header + 16, &points, 4);
  std::memcpy(header + 20, &start, 4);
  std::memcpy(header + 24, &rate, 4);
  std::memcpy(header + 28, &samples, 4);
  std::fwrite(header, 1, sizeof header, f);
  std::vector<float> cloth, colliders;
  spool.rewind();
  for (int i = 0; i < samples; ++i) {
    spool.next(cloth, colliders);
    std::fwrite(cloth.data(), 4, cloth.size(), f);
  }
}

}  // namespace drape::detail
