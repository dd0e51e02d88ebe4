// CacheWriter: frames into the spool (cache_spool.cpp), and at the end one file per format from
// it. The formats are one list, kFormats.
#include <drape/cache.h>
#include <drape/error.h>
#include <drape/output.h>

#include "output/cache_spool.h"

#include <fmt/format.h>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <unordered_map>

namespace drape {

namespace {

struct FormatEntry {
  CacheFormat format;
  const char* name;
  void (*write)(std::FILE*, detail::CacheSpool&);
  // Bytes per frame for v vertices (the frame's share: PC2 and MDD 12 v; GLB 12 v and the
  // weights' growth; USDA about 2 x 3 numbers of ~11 characters).
  std::size_t bytes_per_vertex;
};

constexpr FormatEntry kFormats[] = {
    {CacheFormat::kPc2, "pc2", detail::write_pc2, 12},
    {CacheFormat::kMdd, "mdd", detail::write_mdd, 12},
    {CacheFormat::kGlb, "glb", detail::write_glb, 12},
    {CacheFormat::kUsda, "usda", detail::write_usda, 0},
};

const FormatEntry& entry(CacheFormat format) {
  for (const FormatEntry& e : kFormats)
    if (e.format == format) return e;
  return kFormats[0];
}

std::uint64_t uv_key(float u, float v) {
  std::uint32_t a, b;
  std::memcpy(&a, &u, 4);
  std::memcpy(&b, &v, 4);
  return (std::uint64_t(a) << 32) | b;
}

// The error of a stream whose error flag a format writer's unchecked writes set: errno as the
// failing write left it (cleared before the writer ran), or an input/output error when unset.
std::string last_write_error() {
  return std::strerror(errno != 0 ? errno : EIO);
}

float squared_distance(const std::vector<float>& p, std::size_t a, std::size_t b) {
  float d = 0.0f;
  for (std::size_t k = 0; k < 3; ++k)
    d += (p[3 * a + k] - p[3 * b + k]) * (p[3 * a + k] - p[3 * b + k]);
  return d;
}

}  // namespace

namespace detail {

// Finds, for the vertices new in a frame, the older vertex each was split from: the nearest
// older vertex with the same texture coordinate (a split copies it), or the nearest of all.
class ParentFinder {
 public:
  void find(const std::vector<float>& xyz, const std::vector<float>& uv, std::size_t old_count,
            std::vector<std::int32_t>& parents) {
    const std::size_t n = xyz.size() / 3;
    parents.clear();
    const bool keyed = uv.size() == 2 * n;
    if (keyed)
      for (; indexed_ < old_count; ++indexed_)
        by_uv_[uv_key(uv[2 * indexed_], uv[2 * indexed_ + 1])].push_back(std::int32_t(indexed_));
    for (std::size_t j = old_count; j < n; ++j) {
      std::int32_t best = -1;
      float best_d = 0.0f;
      auto consider = [&](std::size_t i) {
        const float d = squared_distance(xyz, i, j);
        if (best < 0 || d < best_d) best = std::int32_t(i), best_d = d;
      };
      const auto it = keyed ? by_uv_.find(uv_key(uv[2 * j], uv[2 * j + 1])) : by_uv_.end();
      if (it != by_uv_.end())
        for (std::int32_t i : it->second) consider(std::size_t(i));
      else
        for (std::size_t i = 0; i < old_count; ++i) consider(i);
      parents.push_back(best);
    }
  }

 private:
  std::unordered_map<std::uint64_t, std::vector<std::int32_t>> by_uv_;
  std::size_t indexed_ = 0;
};

}  // namespace detail

std::optional<CacheFormat> cache_format(std::string_view name) {
  for (const FormatEntry& e : kFormats)
    if (name == e.name) return e.format;
  return std::nullopt;
}

std::vector<std::string> cache_format_names() {
  std::vector<std::string> names;
  for (const FormatEntry& e : kFormats) names.emplace_back(e.name);
  return names;
}

const char* cache_format_name(CacheFormat format) {
  return entry(format).name;
}

std::string cache_file_name(CacheFormat format) {
  return std::string("cloth.") + entry(format).name;
}

std::size_t cache_bytes_per_frame(CacheFormat format, std::size_t vertices) {
  // USDA: points and normals, each "(x, y, z), " with shortest float32 numbers (~10 characters).
  return format == CacheFormat::kUsda ? 2 * 38 * vertices
                                      : entry(format).bytes_per_vertex * vertices;
}

struct CacheWriter::Scratch {
  std::vector<float> xyz, uv;
  std::vector<std::int32_t> parents, triangles;
  detail::ParentFinder finder;
};

CacheWriter::CacheWriter(const std::string& dir, std::vector<CacheFormat> formats, double fps,
                         int every)
    : spool_(std::make_unique<detail::CacheSpool>(
          (std::filesystem::path(dir) / "cloth.spool.part").string(), fps, every)),
      scratch_(std::make_unique<Scratch>()),
      formats_(std::move(formats)),
      dir_(dir) {}

CacheWriter::~CacheWriter() = default;

int CacheWriter::frames() const {
  return spool_->frames();
}

void CacheWriter::flush() {
  spool_->flush();
}

bool CacheWriter::resume(int last_frame) {
  return spool_->resume(last_frame);
}

void CacheWriter::add_frame(double time, const Model& m, const State& s,
                            const std::vector<CacheMesh>& colliders) {
  Scratch& w = *scratch_;
  const std::size_t n = m.particle_count;
  w.xyz.resize(3 * n);
  w.uv.resize(2 * n);
  for (std::size_t i = 0; i < n; ++i) {
    w.xyz[3 * i] = float(s.x[i]), w.xyz[3 * i + 1] = float(s.y[i]),
              w.xyz[3 * i + 2] = float(s.z[i]);
    w.uv[2 * i] = float(m.u[i]), w.uv[2 * i + 1] = float(m.v[i]);
  }
  w.triangles.clear();
  for (std::size_t t = 0; t < m.triangles.size() / 3; ++t)
    if (triangle_intact(m, s, t))
      w.triangles.insert(w.triangles.end(), m.triangles.begin() + std::ptrdiff_t(3 * t),
                         m.triangles.begin() + std::ptrdiff_t(3 * t + 3));
  w.finder.find(w.xyz, w.uv, frames() ? spool_->vertices() : n, w.parents);
  spool_->add(time, w.xyz, w.parents, w.triangles, w.uv, colliders);
}

void CacheWriter::add_frame(double time, const std::vector<Vec3>& positions,
                            const std::vector<std::int32_t>& triangles,
                            const std::vector<float>& uv, const std::vector<CacheMesh>& colliders) {
  Scratch& w = *scratch_;
  w.xyz.resize(3 * positions.size());
  for (std::size_t i = 0; i < positions.size(); ++i)
    for (int k = 0; k < 3; ++k) w.xyz[3 * i + std::size_t(k)] = float(positions[i][k]);
  w.finder.find(w.xyz, uv, frames() ? spool_->vertices() : positions.size(), w.parents);
  spool_->add(time, w.xyz, w.parents, triangles, uv, colliders);
}

void CacheWriter::discard() {
  spool_->discard();
}

std::vector<std::string> CacheWriter::finish() {
  spool_->close_for_reading();
  std::vector<std::string> written;
  for (CacheFormat format : formats_) {
    const std::string path = (std::filesystem::path(dir_) / cache_file_name(format)).string();
    const std::string part = path + ".part";
    std::FILE* f = std::fopen(part.c_str(), "wb");
    if (!f)
      throw Error(ErrorKind::kIo, fmt::format("{}: cannot write: {}", part, std::strerror(errno)));
    std::vector<char> buffer(1 << 20);
    std::setvbuf(f, buffer.data(), _IOFBF, buffer.size());
    std::string why;
    errno = 0;  // so that a write that fails reports its own error (last_write_error)
    try {
      entry(format).write(f, *spool_);
    } catch (const Error& e) {
      why = e.what();
    } catch (const std::exception& e) {  // fmt::print's own, when a write fails
      why = std::ferror(f) ? last_write_error() : e.what();
    }
    // The buffer holds up to 1 MiB, so a full disk often shows only when it is flushed: errno
    // is read right after the call that failed, never later (it keeps whatever an earlier call
    // left, such as a stat's "No such file or directory").
    if (why.empty() && std::ferror(f)) why = last_write_error();
    if (why.empty() && std::fflush(f) != 0) why = std::strerror(errno);
    if (std::fclose(f) != 0 && why.empty()) why = std::strerror(errno);
    std::error_code ec;
    if (why.empty()) std::filesystem::rename(part, path, ec);
    if (!why.empty() || ec) {
      if (why.empty()) why = ec.message();
      std::filesystem::remove(part, ec);
      throw Error(ErrorKind::kIo, fmt::format("{}: write failed: {}", path, why));
    }
    written.push_back(path);
  }
  spool_->remove();
  return written;
}

}  // namespace drape
