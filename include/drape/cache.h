// Animation caches for other tools: PC2 and MDD point caches, glTF binary (.glb) and USD text
// (.usda). Frames are spooled to disk as they come (one frame in memory at a time) and each file
// is assembled from the spool at the end, when the frame count and the final topology are known.
#pragma once

#include <drape/collider_meshes.h>
#include <drape/model.h>
#include <drape/state.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace drape {

enum class CacheFormat { kPc2, kMdd, kGlb, kUsda };

// "pc2", "mdd", "glb", "usda" (what [output] formats and --format take besides "obj").
std::optional<CacheFormat> cache_format(std::string_view name);
const char* cache_format_name(CacheFormat format);
// Every format's name, in the list's order: "pc2", "mdd", "glb", "usda".
std::vector<std::string> cache_format_names();
// The file a format is written to in a run folder: "cloth.pc2", "cloth.glb", ...
std::string cache_file_name(CacheFormat format);

// A triangle mesh in world coordinates (m): a collider posed at a frame's time.
struct CacheMesh {
  std::string name;
  std::vector<float> positions;         // 3 per vertex
  std::vector<std::int32_t> triangles;  // 3 per triangle, counter-clockwise seen from outside
};

// The colliders as the caches show them, posed at a time: each solid as its shape tessellates
// it, each plane as a square ground of side 2 * ground_half_size, facing its normal. Throws
// Error(kInput) for a collider mesh that cannot be read.
class CacheColliders {
 public:
  CacheColliders(const Settings& settings, double ground_half_size);
  const std::vector<CacheMesh>& at(double t);  // "collider_<k>", then "ground_<k>"

 private:
  ColliderMeshes meshes_;
  double half_size_;
  std::vector<ColliderMesh> solids_;
  std::vector<ColliderPlane> planes_;
  std::vector<CacheMesh> out_;
};

// Half the side of a plane's ground square: the extent of the cloth, at least 0.5 m.
double ground_half_size(const std::vector<Vec3>& positions);

namespace detail {
class CacheSpool;
}

// One run's caches. Torn cloth: every format gets the final topology (the faces intact at the
// last frame, the vertices split by tears appended after the others), and a vertex that did not
// exist yet follows the vertex it was split from, so the mesh looks whole until it tears.
class CacheWriter {
 public:
  // The files go to dir/cache_file_name(f); the spool is dir/cloth.spool.part until finish().
  // `fps`: frames per second of the cached frames (the run's fps / its output.every); `every`:
  // the run's frames per cached frame (output.every), PC2's sample rate.
  CacheWriter(const std::string& dir, std::vector<CacheFormat> formats, double fps, int every = 1);
  ~CacheWriter();
  CacheWriter(const CacheWriter&) = delete;
  CacheWriter& operator=(const CacheWriter&) = delete;

  // A frame from the simulation: the faces not torn, the colliders posed at `time` (s; same
  // meshes and vertex counts every frame). Vertices new since the last frame find their source
  // by texture coordinate, then position. Throws Error(kIo).
  void add_frame(double time, const Model& model, const State& state,
                 const std::vector<CacheMesh>& colliders);
  // A frame from positions, faces and texture coordinates (an OBJ frame; `uv`: 2 per vertex,
  // or empty). New vertices find their source as the simulation's do: by texture coordinate,
  // then position (without uv: the nearest older vertex).
  void add_frame(double time, const std::vector<Vec3>& positions,
                 const std::vector<std::int32_t>& triangles, const std::vector<float>& uv,
                 const std::vector<CacheMesh>& colliders);
  // Drops the frames after `last_frame` (0-based) from an earlier run's spool in the same
  // folder and continues it (a resumed run). False when there is no such spool.
  bool resume(int last_frame);
  // Puts the frames added so far on disk (a run does before each checkpoint, so that a killed
  // run's spool holds every frame up to it). Throws Error(kIo).
  void flush();
  int frames() const;
  // Writes every format's file (atomically: .part, then renamed) and removes the spool;
  // returns the paths written. Throws Error(kIo).
  std::vector<std::string> finish();
  // Removes the spool if this writer wrote one (a failed export: nothing to resume). Without
  // it a writer leaves its spool, as a killed run does, for resume().
  void discard();

 private:
  struct Scratch;  // one frame's arrays, reused
  std::unique_ptr<detail::CacheSpool> spool_;
  std::unique_ptr<Scratch> scratch_;
  std::vector<CacheFormat> formats_;
  std::string dir_;
};

// Bytes per frame of each format for a cloth of `vertices` (the README's table): the frame's
// share of the file, headers and topology left out.
std::size_t cache_bytes_per_frame(CacheFormat format, std::size_t vertices);

}  // namespace drape
