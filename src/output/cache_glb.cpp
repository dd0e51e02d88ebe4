// glTF 2.0 binary (.glb; Khronos glTF 2.0 spec, section 4.4 "GLB File Format Specification"):
// a 12-byte header, a JSON chunk and a BIN chunk. Each moving mesh has one morph target per frame
// (its displacement from frame 0) and an animation of its weights that turns on target k at
// frame k's time: Blender's importer reads that as shape keys with keyed values, three.js,
// Unity and Unreal as morph targets. The BIN chunk is streamed from the spool after the JSON,
// whose accessors need the frame count and each target's bounds (a first pass).
#include "output/cache_spool.h"

#include <drape/error.h>

#include <fmt/format.h>
#include <algorithm>
#include <limits>

namespace drape::detail {

namespace {

struct GlbMesh {
  std::string name;
  std::size_t vertices = 0;
  const std::vector<std::int32_t>* triangles = nullptr;
  const std::vector<float>* uv = nullptr;  // cloth only
  bool animated = false;
  std::size_t first = 0;  // where its positions start in the frame's list (cloth or colliders)
  bool cloth = false;
  std::vector<float> base, normals;  // frame 0
  std::vector<float> bounds;         // per frame: min xyz, max xyz of the displacement
};

struct Json {
  std::string accessors, views, meshes;
  std::size_t accessor_count = 0, view_count = 0, offset = 0;
  // A buffer view of `bytes` at the current offset; returns its index.
  // `stride`: given when several vertex accessors share the view (glTF 2.0, 3.6.2.4).
  std::size_t view(std::size_t bytes, int target, int stride = 0) {
    if (view_count++) views += ",";
    views += fmt::format("{{\"buffer\":0,\"byteOffset\":{},\"byteLength\":{}{}{}}}", offset, bytes,
                         target ? fmt::format(",\"target\":{}", target) : "",
                         stride ? fmt::format(",\"byteStride\":{}", stride) : "");
    offset += bytes;
    return view_count - 1;
  }
  std::size_t accessor(std::size_t view, std::size_t byte_offset, std::size_t count, int type_size,
                       const std::string& extra, int component = 5126) {
    static const char* types[] = {"", "SCALAR", "VEC2", "VEC3"};
    if (accessor_count++) accessors += ",";
    accessors += fmt::format(
        "{{\"bufferView\":{},\"byteOffset\":{},\"componentType\":{},\"count\":{},\"type\":\"{}\"{}}"
        "}",
        view, byte_offset, component, count, types[type_size], extra);
    return accessor_count - 1;
  }
};

std::string bounds_json(const float* lo, const float* hi) {
  return fmt::format(",\"min\":[{},{},{}],\"max\":[{},{},{}]", lo[0], lo[1], lo[2], hi[0], hi[1],
                     hi[2]);
}

void bounds_of(const float* p, std::size_t vertices, float* lo, float* hi) {
  for (int d = 0; d < 3; ++d)
    lo[d] = std::numeric_limits<float>::max(), hi[d] = std::numeric_limits<float>::lowest();
  for (std::size_t i = 0; i < vertices; ++i)
    for (int d = 0; d < 3; ++d)
      lo[d] = std::min(lo[d], p[3 * i + d]), hi[d] = std::max(hi[d], p[3 * i + d]);
  if (vertices == 0)
    for (int d = 0; d < 3; ++d) lo[d] = hi[d] = 0.0f;
}

std::vector<GlbMesh> glb_meshes(const CacheSpool& spool) {
  std::vector<GlbMesh> meshes(1);
  meshes[0].name = "cloth", meshes[0].vertices = spool.vertices(), meshes[0].cloth = true;
  meshes[0].triangles = &spool.triangles(), meshes[0].animated = true;
  if (spool.uv().size() == 2 * spool.vertices()) meshes[0].uv = &spool.uv();
  std::size_t first = 0;
  for (const SpoolMesh& c : spool.colliders()) {
    GlbMesh m;
    m.name = c.name, m.vertices = c.vertices, m.triangles = &c.triangles, m.animated = c.animated;
    m.first = first, first += 3 * c.vertices;
    meshes.push_back(std::move(m));
  }
  return meshes;
}

// Pass 1: frame 0 (the base) and each frame's displacement bounds.
void first_pass(CacheSpool& spool, std::vector<GlbMesh>& meshes) {
  std::vector<float> cloth, colliders, delta;
  spool.rewind();
  for (int f = 0; f < spool.frames(); ++f) {
    spool.next(cloth, colliders);
    for (GlbMesh& m : meshes) {
      const float* p = (m.cloth ? cloth.data() : colliders.data()) + m.first;
      if (f == 0) {
        m.base.assign(p, p + 3 * m.vertices);
        cache_normals(m.base, *m.triangles, m.normals);
      }
      if (!m.animated) continue;
      delta.resize(3 * m.vertices);
      for (std::size_t i = 0; i < delta.size(); ++i) delta[i] = p[i] - m.base[i];
      float lo[3], hi[3];
      bounds_of(delta.data(), m.vertices, lo, hi);
      m.bounds.insert(m.bounds.end(), {lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]});
    }
  }
}

// The JSON of a mesh and its static data's accessors (positions, normals, uv, indices).
void mesh_json(Json& j, const GlbMesh& m, std::size_t targets_view, std::size_t& target_offset,
               std::size_t frame_bytes, int frames) {
  float lo[3], hi[3];
  bounds_of(m.base.data(), m.vertices, lo, hi);
  const std::size_t v3 = 12 * m.vertices;
  const std::size_t pos = j.accessor(j.view(v3, 34962), 0, m.vertices, 3, bounds_json(lo, hi));
  const std::size_t nrm = j.accessor(j.view(v3, 34962), 0, m.vertices, 3, "");
  std::string attributes = fmt::format("\"POSITION\":{},\"NORMAL\":{}", pos, nrm);
  if (m.uv)
    attributes += fmt::format(",\"TEXCOORD_0\":{}",
                              j.accessor(j.view(8 * m.vertices, 34962), 0, m.vertices, 2, ""));
  const std::size_t idx_count = m.triangles->size();
  const std::size_t idx = j.accessor(j.view(4 * idx_count, 34963), 0, idx_count, 1, "", 5125);
  std::string targets, names;
  if (m.animated)
    for (int f = 0; f < frames; ++f) {
      const float* b = &m.bounds[6 * std::size_t(f)];
      const std::size_t a = j.accessor(targets_view, target_offset + std::size_t(f) * frame_bytes,
                                       m.vertices, 3, bounds_json(b, b + 3));
      targets += fmt::format("{}{{\"POSITION\":{}}}", f ? "," : "", a);
      names += fmt::format("{}\"frame_{:04d}\"", f ? "," : "", f);
    }
  if (m.animated) target_offset += v3;
  if (!j.meshes.empty()) j.meshes += ",";
  j.meshes += fmt::format(
      "{{\"name\":\"{}\",\"primitives\":[{{\"attributes\":{{{}}},\"indices\":{},\"mode\":4{}}}]{}}"
      "}",
      m.name, attributes, idx, m.animated ? ",\"targets\":[" + targets + "]" : "",
      m.animated ? ",\"extras\":{\"targetNames\":[" + names + "]}" : "");
}

void put(std::FILE* f, const std::vector<float>& v) {
  std::fwrite(v.data(), 4, v.size(), f);
}

// The JSON chunk (padded to 4 bytes); j.offset is then the BIN chunk's length.
std::string glb_json(const CacheSpool& spool, const std::vector<GlbMesh>& meshes, Json& j) {
  const int frames = spool.frames();
  const std::size_t nf = std::size_t(frames);
  std::size_t frame_bytes = 0;  // every moving mesh's displacement, per frame
  for (const GlbMesh& m : meshes) frame_bytes += m.animated ? 12 * m.vertices : 0;
  const std::size_t times =
      j.accessor(j.view(4 * nf, 0), 0, nf, 1,
                 fmt::format(",\"min\":[{}],\"max\":[{}]", float(spool.times().front()),
                             float(spool.times().back())));
  const std::size_t weights = j.accessor(j.view(4 * nf * nf, 0), 0, nf * nf, 1, "");
  // The static data's views (3 a mesh, and the cloth's uv), then one view of every target.
  const std::size_t targets_view = j.view_count + 3 * meshes.size() + (meshes[0].uv ? 1 : 0);
  std::size_t target_offset = 0;
  for (const GlbMesh& m : meshes) mesh_json(j, m, targets_view, target_offset, frame_bytes, frames);
  j.view(frame_bytes * nf, 34962, 12);
  std::string nodes, channels, node_list;
  for (std::size_t i = 0; i < meshes.size(); ++i) {
    nodes += fmt::format("{}{{\"name\":\"{}\",\"mesh\":{}}}", i ? "," : "", meshes[i].name, i);
    node_list += fmt::format("{}{}", i ? "," : "", i);
    if (meshes[i].animated)
      channels += fmt::format("{}{{\"sampler\":0,\"target\":{{\"node\":{},\"path\":\"weights\"}}}}",
                              channels.empty() ? "" : ",", i);
  }
  std::string json = fmt::format(
      "{{\"asset\":{{\"version\":\"2.0\",\"generator\":\"drape\"}},\"scene\":0,"
      "\"scenes\":[{{\"name\":\"drape\",\"nodes\":[{}],\"extras\":{{\"fps\":{},\"frames\":{}}}}}],"
      "\"nodes\":[{}],\"meshes\":[{}],\"animations\":[{{\"name\":\"drape\",\"channels\":[{}],"
      "\"samplers\":[{{\"input\":{},\"output\":{},\"interpolation\":\"LINEAR\"}}]}}],"
      "\"accessors\":[{}],\"bufferViews\":[{}],\"buffers\":[{{\"byteLength\":{}}}]}}",
      node_list, spool.fps(), frames, nodes, j.meshes, channels, times, weights, j.accessors,
      j.views, j.offset);
  while (json.size() % 4) json += ' ';
  return json;
}

// The BIN chunk's content, in the order glb_json laid it out.
void write_bin(std::FILE* f, CacheSpool& spool, const std::vector<GlbMesh>& meshes) {
  const std::size_t nf = std::size_t(spool.frames());
  std::vector<float> buffer;
  for (double t : spool.times()) buffer.push_back(float(t));
  put(f, buffer);
  buffer.assign(nf, 0.0f);  // weights at frame k: 1 for target k, 0 for the others
  for (std::size_t k = 0; k < nf; ++k) {
    buffer[k] = 1.0f;
    put(f, buffer);
    buffer[k] = 0.0f;
  }
  for (const GlbMesh& m : meshes) {
    put(f, m.base);
    put(f, m.normals);
    if (m.uv) put(f, *m.uv);
    std::vector<std::uint32_t> idx(m.triangles->begin(), m.triangles->end());
    std::fwrite(idx.data(), 4, idx.size(), f);
  }
  std::vector<float> cloth, colliders;
  spool.rewind();
  for (std::size_t fr = 0; fr < nf; ++fr) {
    spool.next(cloth, colliders);
    for (const GlbMesh& m : meshes) {
      if (!m.animated) continue;
      const float* p = (m.cloth ? cloth.data() : colliders.data()) + m.first;
      buffer.resize(3 * m.vertices);
      for (std::size_t i = 0; i < buffer.size(); ++i) buffer[i] = p[i] - m.base[i];
      put(f, buffer);
    }
  }
}

}  // namespace

void write_glb(std::FILE* f, CacheSpool& spool) {
  std::vector<GlbMesh> meshes = glb_meshes(spool);
  first_pass(spool, meshes);
  Json j;
  const std::string json = glb_json(spool, meshes, j);
  const std::uint64_t total = 12 + 8 + json.size() + 8 + j.offset;
  if (total > std::numeric_limits<std::uint32_t>::max())
    throw Error(ErrorKind::kIo, fmt::format("a .glb file is limited to 4 GiB (its length is a "
                                            "32-bit number) and this run needs {:.3g} GiB: write "
                                            "pc2, mdd or usda, or fewer frames (output.every)",
                                            double(total) / double(1u << 30)));
  const std::uint32_t header[5] = {0x46546C67u, 2u, std::uint32_t(total),
                                   std::uint32_t(json.size()), 0x4E4F534Au};  // "glTF", "JSON"
  std::fwrite(header, 4, 5, f);
  std::fwrite(json.data(), 1, json.size(), f);
  const std::uint32_t bin[2] = {std::uint32_t(j.offset), 0x004E4942u};  // "BIN"
  std::fwrite(bin, 4, 2, f);
  write_bin(f, spool, meshes);
}

}  // namespace drape::detail
