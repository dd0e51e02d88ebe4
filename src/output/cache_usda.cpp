// USD as text (.usda; Pixar's USD crate-free text form, UsdGeomMesh schema): one Mesh prim for
// the cloth with points and normals as timeSamples (one sample per frame, time codes = frame
// numbers at timeCodesPerSecond = the frame rate), and one per collider, static or sampled.
// Written in passes over the spool: the header needs the last time code, and each attribute's
// samples come together.
#include "output/cache_spool.h"

#include <fmt/format.h>

namespace drape::detail {

namespace {

void print_vectors(std::FILE* f, const float* p, std::size_t n) {
  fmt::memory_buffer out;
  out.push_back('[');
  for (std::size_t i = 0; i < n; ++i)
    fmt::format_to(std::back_inserter(out), "{}({}, {}, {})", i ? ", " : "", p[3 * i], p[3 * i + 1],
                   p[3 * i + 2]);
  out.push_back(']');
  std::fwrite(out.data(), 1, out.size(), f);
}

void print_topology(std::FILE* f, const std::vector<std::int32_t>& triangles) {
  fmt::memory_buffer out;
  fmt::format_to(std::back_inserter(out), "        int[] faceVertexCounts = [");
  for (std::size_t t = 0; t < triangles.size() / 3; ++t)
    fmt::format_to(std::back_inserter(out), "{}3", t ? ", " : "");
  fmt::format_to(std::back_inserter(out), "]\n        int[] faceVertexIndices = [");
  for (std::size_t i = 0; i < triangles.size(); ++i)
    fmt::format_to(std::back_inserter(out), "{}{}", i ? ", " : "", triangles[i]);
  fmt::format_to(std::back_inserter(out), "]\n");
  std::fwrite(out.data(), 1, out.size(), f);
}

// `attribute`'s samples at every frame: the cloth's points (-1) or normals (-2), or collider i's
// points.
void print_samples(std::FILE* f, CacheSpool& spool, const char* declaration, int which) {
  fmt::print(f, "        {}.timeSamples = {{\n", declaration);
  std::vector<float> cloth, colliders, normals;
  std::size_t first = 0;
  for (int i = 0; i < which; ++i) first += 3 * spool.colliders()[std::size_t(i)].vertices;
  spool.rewind();
  for (int frame = 0; frame < spool.frames(); ++frame) {
    spool.next(cloth, colliders);
    fmt::print(f, "            {}: ", frame);
    if (which == -1) {
      print_vectors(f, cloth.data(), spool.vertices());
    } else if (which == -2) {
      cache_normals(cloth, spool.triangles(), normals);
      print_vectors(f, normals.data(), spool.vertices());
    } else {
      print_vectors(f, colliders.data() + first, spool.colliders()[std::size_t(which)].vertices);
    }
    fmt::print(f, ",\n");
  }
  fmt::print(f, "        }}\n");
}

void print_collider(std::FILE* f, CacheSpool& spool, int i) {
  const SpoolMesh& c = spool.colliders()[std::size_t(i)];
  fmt::print(f, "\n    def Mesh \"{}\"\n    {{\n", c.name);
  print_topology(f, c.triangles);
  fmt::print(f, "        uniform token subdivisionScheme = \"none\"\n");
  if (c.animated) {
    print_samples(f, spool, "point3f[] points", i);
  } else {
    fmt::print(f, "        point3f[] points = ");
    print_vectors(f, c.first.data(), c.vertices);
    fmt::print(f, "\n");
  }
  fmt::print(f, "    }}\n");
}

}  // namespace

void write_usda(std::FILE* f, CacheSpool& spool) {
  fmt::print(f,
             "#usda 1.0\n(\n    defaultPrim = \"drape\"\n    startTimeCode = 0\n"
             "    endTimeCode = {}\n    timeCodesPerSecond = {}\n    framesPerSecond = {}\n"
             "    upAxis = \"Y\"\n    metersPerUnit = 1\n)\n\ndef Xform \"drape\"\n{{\n"
             "    def Mesh \"cloth\"\n    {{\n        uniform bool doubleSided = 1\n",
             spool.frames() - 1, spool.fps(), spool.fps());
  print_topology(f, spool.triangles());
  fmt::print(f, "        uniform token subdivisionScheme = \"none\"\n");
  print_samples(f, spool, "point3f[] points", -1);
  fmt::print(f,
             "        normal3f[] normals (\n            interpolation = \"vertex\"\n        )\n");
  print_samples(f, spool, "normal3f[] normals", -2);
  if (spool.uv().size() == 2 * spool.vertices()) {
    fmt::memory_buffer out;
    fmt::format_to(std::back_inserter(out), "        texCoord2f[] primvars:st = [");
    for (std::size_t i = 0; i < spool.vertices(); ++i)
      fmt::format_to(std::back_inserter(out), "{}({}, {})", i ? ", " : "", spool.uv()[2 * i],
                     spool.uv()[2 * i + 1]);
    fmt::format_to(std::back_inserter(out),
                   "] (\n            interpolation = \"vertex\"\n"
                   "        )\n");
    std::fwrite(out.data(), 1, out.size(), f);
  }
  fmt::print(f, "    }}\n");
  for (std::size_t i = 0; i < spool.colliders().size(); ++i) print_collider(f, spool, int(i));
  fmt::print(f, "}}\n");
}

}  // namespace drape::detail
