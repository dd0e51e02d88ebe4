// run.toml (what made a run folder) and reading OBJ frames back, for `drape render`.
#include <drape/error.h>
#include <drape/output.h>

#include "io/obj_reader.h"
#include "io/toml_reader.h"

#include <fmt/format.h>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace drape {

namespace {

std::string read_text(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw Error(ErrorKind::kIo, fmt::format("{}: no such file", path));
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  if (!in) throw Error(ErrorKind::kIo, fmt::format("{}: cannot read the file", path));
  return text.str();
}

// An OBJ frame, streamed (read_obj_file); Error(kIo) when there is no such file.
detail::TriangleMesh read_frame(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw Error(ErrorKind::kIo, fmt::format("{}: no such file", path));
  return detail::read_obj_file(path, path);
}

}  // namespace

void write_run_record(const std::string& path, const RunRecord& r) {
  toml::table t{{"scene", r.scene}, {"frames", r.frames}, {"every", r.every},
                {"fps", r.fps},     {"render", r.render}, {"checkpoint_every", r.checkpoint_every}};
  if (!r.fingerprint.empty()) t.insert("fingerprint", r.fingerprint);
  if (!r.sets.empty()) {
    toml::array sets;
    for (const std::string& s : r.sets) sets.push_back(s);
    t.insert("set", sets);
  }
  std::ostringstream text;
  text << "# What made this folder (drape run); `drape render` reads it.\n" << t << "\n";
  const std::string tmp = path + ".part";
  std::error_code ec, ignored;
  bool ok = false;
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text.str();
    out.close();
    ok = bool(out);
  }
  if (!ok) {
    std::filesystem::remove(tmp, ignored);  // no partial file left behind
    throw Error(ErrorKind::kIo, fmt::format("{}: cannot write", path));
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ignored);
    throw Error(ErrorKind::kIo, fmt::format("{}: cannot replace it: {}", path, ec.message()));
  }
}

RunRecord read_run_record(const std::string& path) {
  const std::string text = read_text(path);
  const toml::table root = detail::parse_toml(text, path);
  RunRecord r;
  detail::TableReader reader(root, "", path);
  if (!reader.has("scene")) reader.fail("scene", "missing: the scene this folder was run from");
  reader.read("scene", r.scene);
  reader.read_strings("set", r.sets);
  reader.read("frames", r.frames, detail::Range::closed(0, 1e9));
  reader.read("every", r.every, detail::Range::closed(1, 1e9));
  reader.read("fps", r.fps, detail::Range::closed(1, 1e6));
  reader.read("fingerprint", r.fingerprint);
  if (!r.fingerprint.empty() &&
      (r.fingerprint.size() != 16 ||
       r.fingerprint.find_first_not_of("0123456789abcdef") != std::string::npos))
    reader.fail("fingerprint", "must be 16 hexadecimal digits, as drape run writes it");
  reader.read("render", r.render);
  reader.read("checkpoint_every", r.checkpoint_every, detail::Range::closed(0, 1e9));
  reader.finish();
  return r;
}

void read_obj_frame(const std::string& path, std::vector<Vec3>& positions,
                    std::vector<std::int32_t>& triangles) {
  detail::TriangleMesh m = read_frame(path);
  positions = std::move(m.positions);
  triangles = std::move(m.triangles);
}

void read_obj_frame(const std::string& path, std::vector<Vec3>& positions,
                    std::vector<std::int32_t>& triangles, std::vector<float>& uv) {
  detail::TriangleMesh m = read_frame(path);
  const std::size_t n = m.positions.size();
  if (m.texcoords.size() == 2 * n) {
    uv = std::move(m.texcoords);
  } else {
    uv.resize(2 * n);
    for (std::size_t i = 0; i < n; ++i) uv[2 * i] = float(m.u[i]), uv[2 * i + 1] = float(m.v[i]);
  }
  positions = std::move(m.positions);
  triangles = std::move(m.triangles);
}

}  // namespace drape
