// The caches' spool: every frame's cloth and collider positions, written to one file as the run
// goes (float32, one frame in memory), read back frame by frame when the caches are assembled.
// The format writers (cache_pc2.cpp, cache_mdd.cpp, cache_glb.cpp, cache_usda.cpp) see only this.
#pragma once

#include <drape/cache.h>

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace drape::detail {

// A collider as the caches carry it: its topology, and whether it moves during the run.
struct SpoolMesh {
  std::string name;
  std::vector<std::int32_t> triangles;
  std::size_t vertices = 0;
  bool animated = false;
  std::vector<float> first;  // positions at the first frame, 3 per vertex
};

class CacheSpool {
 public:
  CacheSpool(std::string path, double fps, int every);
  ~CacheSpool();
  CacheSpool(const CacheSpool&) = delete;
  CacheSpool& operator=(const CacheSpool&) = delete;

  // Writing. `parents`: for each vertex past the last frame's count, the older vertex it was
  // split from (so parents.size() == vertices - last count). `triangles` and `uv` (2 per vertex,
  // or empty) are kept as the latest topology.
  void add(double time, const std::vector<float>& xyz, const std::vector<std::int32_t>& parents,
           const std::vector<std::int32_t>& triangles, const std::vector<float>& uv,
           const std::vector<CacheMesh>& colliders);
  // Keeps the frames 0..last_frame of an earlier spool at the same path; false if none.
  bool resume(int last_frame);
  void close_for_reading();  // flushes; throws Error(kIo) if the spool could not be written
  void flush();              // the records so far on disk; throws Error(kIo)
  void remove();             // deletes the spool file
  void discard();            // deletes it if this spool wrote it (not a killed run's)

  // What the formats read.
  double fps() const { return fps_; }
  int every() const { return every_; }  // the run's frames per cached frame
  int frames() const { return int(times_.size()); }
  std::size_t vertices() const { return parent_.size(); }  // the final count
  const std::vector<double>& times() const { return times_; }
  const std::vector<std::int32_t>& triangles() const { return triangles_; }  // final
  const std::vector<float>& uv() const { return uv_; }  // final, 2 per vertex, or empty
  const std::vector<SpoolMesh>& colliders() const { return colliders_; }
  // Sequential reading from the first frame: each call gives one frame's cloth positions in the
  // final numbering (3 * vertices() floats) and every collider's, in order.
  void rewind();
  void next(std::vector<float>& cloth, std::vector<float>& colliders);

 private:
  struct Record {  // before each frame's data
    std::int32_t vertices, parents, collider_floats, pad;
    double time;
  };
  void take_colliders(const std::vector<CacheMesh>& colliders);
  bool read_record(std::FILE* f, Record& r, std::vector<std::int32_t>& parents,
                   std::vector<float>& data);
  void write_record(const Record& r, const std::vector<std::int32_t>& parents, const float* xyz,
                    std::size_t xyz_floats, const std::vector<float>& collider);

  std::string path_;
  double fps_;
  int every_;
  std::FILE* file_ = nullptr;
  bool failed_ = false;
  bool wrote_ = false;  // this spool created the file at path_
  std::vector<double> times_;
  std::vector<std::int32_t> parent_;  // per final vertex: itself, or the vertex it came from
  std::vector<std::int32_t> triangles_;
  std::vector<float> uv_;
  std::vector<SpoolMesh> colliders_;
  std::vector<float> collider_scratch_, read_scratch_;
  std::vector<float> resumed_first_;  // a resumed spool's colliders at frame 0
  std::size_t first_offset_ = 0;      // take_colliders: where the last collider starts
  std::vector<std::int32_t> parent_scratch_;
};

// Smooth (area-weighted) unit normals of `xyz` (3 per vertex) over `triangles`, into `normals`.
void cache_normals(const std::vector<float>& xyz, const std::vector<std::int32_t>& triangles,
                   std::vector<float>& normals);

// The format writers: each writes its whole file to `f` from the spool (rewound first).
void write_pc2(std::FILE* f, CacheSpool& spool);
void write_mdd(std::FILE* f, CacheSpool& spool);
void write_glb(std::FILE* f, CacheSpool& spool);
void write_usda(std::FILE* f, CacheSpool& spool);

}  // namespace drape::detail
