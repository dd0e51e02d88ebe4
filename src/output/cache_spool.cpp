#include "output/cache_spool.h"

#include <drape/error.h>

#include <fmt/format.h>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>

namespace drape::detail {

CacheSpool::CacheSpool(std::string path, double fps, int every)
    : path_(std::move(path)), fps_(fps), every_(every) {}

CacheSpool::~CacheSpool() {
  if (file_) std::fclose(file_);
}

void CacheSpool::take_colliders(const std::vector<CacheMesh>& colliders) {
  if (colliders_.empty() && !colliders.empty()) {
    for (const CacheMesh& c : colliders) {
      SpoolMesh m;
      m.name = c.name, m.triangles = c.triangles, m.vertices = c.positions.size() / 3;
      const std::size_t at = 3 * (colliders_.empty() ? 0 : colliders_.back().vertices) +
                             (colliders_.empty() ? 0 : first_offset_);
      first_offset_ = at;
      if (at + 3 * m.vertices <= resumed_first_.size())  // a resumed spool's frame 0
        m.first.assign(resumed_first_.begin() + std::ptrdiff_t(at),
                       resumed_first_.begin() + std::ptrdiff_t(at + 3 * m.vertices));
      colliders_.push_back(std::move(m));
    }
  }
  if (colliders.size() != colliders_.size())
    throw Error(ErrorKind::kIo, fmt::format("{}: the colliders changed during the run", path_));
  collider_scratch_.clear();
  for (std::size_t i = 0; i < colliders.size(); ++i) {
    SpoolMesh& m = colliders_[i];
    const std::vector<float>& p = colliders[i].positions;
    if (p.size() != 3 * m.vertices)
      throw Error(ErrorKind::kIo,
                  fmt::format("{}: collider {} changed its vertex count", path_, m.name));
    if (m.first.empty())
      m.first = p;
    else if (!m.animated && p != m.first)
      m.animated = true;
    collider_scratch_.insert(collider_scratch_.end(), p.begin(), p.end());
  }
}

void CacheSpool::write_record(const Record& r, const std::vector<std::int32_t>& parents,
                              const float* xyz, std::size_t xyz_floats,
                              const std::vector<float>& collider) {
  if (!file_) {
    file_ = std::fopen(path_.c_str(), "wb");
    if (!file_)
      throw Error(ErrorKind::kIo, fmt::format("{}: cannot write: {}", path_, std::strerror(errno)));
    wrote_ = true;
  }
  // fwrite of nothing may not be handed a null pointer (an empty vector's data()).
  const auto put = [this](const void* p, std::size_t n) {
    return n == 0 || std::fwrite(p, 4, n, file_) == n;
  };
  bool ok = std::fwrite(&r, sizeof r, 1, file_) == 1;
  ok = ok && put(parents.data(), parents.size());
  ok = ok && put(xyz, xyz_floats);
  ok = ok && put(collider.data(), collider.size());
  if (!ok)
    throw Error(ErrorKind::kIo, fmt::format("{}: write failed: {}", path_, std::strerror(errno)));
}

void CacheSpool::add(double time, const std::vector<float>& xyz,
                     const std::vector<std::int32_t>& parents,
                     const std::vector<std::int32_t>& triangles, const std::vector<float>& uv,
                     const std::vector<CacheMesh>& colliders) {
  take_colliders(colliders);
  const std::size_t n = xyz.size() / 3;
  if (n != parent_.size() + parents.size() && !(times_.empty() && parents.empty()))
    throw Error(ErrorKind::kIo,
                fmt::format("{}: frame {} has {} vertices, fewer than the {} before it: a "
                            "cloth only gains vertices (by tearing)",
                            path_, times_.size(), n, parent_.size()));
  if (times_.empty())
    for (std::size_t i = 0; i < n; ++i) parent_.push_back(std::int32_t(i));
  else
    parent_.insert(parent_.end(), parents.begin(), parents.end());
  const Record r{std::int32_t(n), std::int32_t(parents.size()),
                 std::int32_t(collider_scratch_.size()), 0, time};
  write_record(r, parents, xyz.data(), xyz.size(), collider_scratch_);
  times_.push_back(time);
  triangles_.assign(triangles.begin(), triangles.end());
  uv_.assign(uv.begin(), uv.end());
}

bool CacheSpool::read_record(std::FILE* f, Record& r, std::vector<std::int32_t>& parents,
                             std::vector<float>& data) {
  if (std::fread(&r, sizeof r, 1, f) != 1 || r.vertices < 0 || r.parents < 0 ||
      r.parents > r.vertices || r.collider_floats < 0)
    return false;
  parents.resize(std::size_t(r.parents));
  data.resize(3 * std::size_t(r.vertices) + std::size_t(r.collider_floats));
  const auto get = [f](void* p, std::size_t n) { return n == 0 || std::fread(p, 4, n, f) == n; };
  return get(parents.data(), parents.size()) && get(data.data(), data.size());
}

bool CacheSpool::resume(int last_frame) {
  namespace fs = std::filesystem;
  const std::string old = path_ + ".old";
  std::error_code ec;
  if (!fs::is_regular_file(path_, ec)) return false;
  fs::rename(path_, old, ec);
  if (ec) throw Error(ErrorKind::kIo, fmt::format("{}: cannot move: {}", path_, ec.message()));
  std::FILE* in = std::fopen(old.c_str(), "rb");
  Record r{};
  std::vector<float> collider;
  while (in && frames() <= last_frame && read_record(in, r, parent_scratch_, read_scratch_)) {
    if (times_.empty())
      for (std::int32_t i = 0; i < r.vertices; ++i) parent_.push_back(i);
    else
      parent_.insert(parent_.end(), parent_scratch_.begin(), parent_scratch_.end());
    const std::size_t cloth = 3 * std::size_t(r.vertices);
    collider.assign(read_scratch_.begin() + std::ptrdiff_t(cloth), read_scratch_.end());
    if (times_.empty()) resumed_first_ = collider;
    write_record(r, parent_scratch_, read_scratch_.data(), cloth, collider);
    times_.push_back(r.time);
  }
  if (in) std::fclose(in);
  fs::remove(old, ec);
  return frames() == last_frame + 1;
}

void CacheSpool::flush() {
  if (file_ && std::fflush(file_) != 0)
    throw Error(ErrorKind::kIo, fmt::format("{}: write failed: {}", path_, std::strerror(errno)));
}

void CacheSpool::close_for_reading() {
  if (!file_) throw Error(ErrorKind::kIo, fmt::format("{}: no frame was written", path_));
  // The last frames are still in the stream's buffer: a full disk shows here, and errno is
  // read right after the call that failed.
  const bool flushed = std::fflush(file_) == 0;
  const int error = flushed ? 0 : errno;
  const bool closed = std::fclose(file_) == 0;
  const int close_error = closed ? 0 : errno;
  file_ = nullptr;
  if (!flushed || !closed)
    throw Error(ErrorKind::kIo, fmt::format("{}: write failed: {}", path_,
                                            std::strerror(flushed ? close_error : error)));
}

void CacheSpool::remove() {
  if (file_) std::fclose(file_);
  file_ = nullptr;
  std::error_code ec;
  std::filesystem::remove(path_, ec);
}

void CacheSpool::discard() {
  if (wrote_) remove();
  if (file_) std::fclose(file_);
  file_ = nullptr;
}

void CacheSpool::rewind() {
  if (file_) std::fclose(file_);
  file_ = std::fopen(path_.c_str(), "rb");
  if (!file_)
    throw Error(ErrorKind::kIo, fmt::format("{}: cannot read: {}", path_, std::strerror(errno)));
}

void CacheSpool::next(std::vector<float>& cloth, std::vector<float>& colliders) {
  Record r{};
  if (!read_record(file_, r, parent_scratch_, read_scratch_))
    throw Error(ErrorKind::kIo, fmt::format("{}: truncated", path_));
  const std::size_t n = std::size_t(r.vertices), total = parent_.size();
  cloth.resize(3 * total);
  std::copy(read_scratch_.begin(), read_scratch_.begin() + std::ptrdiff_t(3 * n), cloth.begin());
  // A vertex not split off yet sits where its source is (parents come before their copies).
  for (std::size_t j = n; j < total; ++j)
    for (std::size_t k = 0; k < 3; ++k) cloth[3 * j + k] = cloth[3 * std::size_t(parent_[j]) + k];
  colliders.assign(read_scratch_.begin() + std::ptrdiff_t(3 * n), read_scratch_.end());
}

void cache_normals(const std::vector<float>& xyz, const std::vector<std::int32_t>& triangles,
                   std::vector<float>& normals) {
  normals.assign(xyz.size(), 0.0f);
  for (std::size_t t = 0; t + 2 < triangles.size(); t += 3) {
    const float* a = &xyz[3 * std::size_t(triangles[t])];
    const float* b = &xyz[3 * std::size_t(triangles[t + 1])];
    const float* c = &xyz[3 * std::size_t(triangles[t + 2])];
    const float e[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const float g[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const float n[3] = {e[1] * g[2] - e[2] * g[1], e[2] * g[0] - e[0] * g[2],
                        e[0] * g[1] - e[1] * g[0]};  // twice the area, so area-weighted
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d) normals[3 * std::size_t(triangles[t + k]) + d] += n[d];
  }
  for (std::size_t i = 0; i + 2 < normals.size(); i += 3) {
    const float len = std::sqrt(normals[i] * normals[i] + normals[i + 1] * normals[i + 1] +
                                normals[i + 2] * normals[i + 2]);
    if (len > 0.0f)
      for (int d = 0; d < 3; ++d) normals[i + std::size_t(d)] /= len;
    else
      normals[i + 1] = 1.0f;
  }
}

}  // namespace drape::detail
