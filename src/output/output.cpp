#include <drape/error.h>
#include <drape/output.h>

#include <fmt/format.h>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

namespace drape {

bool triangle_intact(const Model& m, const State& s, std::size_t t) {
  for (int e = 0; e < 3; ++e) {
    const std::int32_t spring = m.triangle_springs[3 * t + std::size_t(e)];
    if (spring >= 0 && s.broken[std::size_t(spring)]) return false;
  }
  return true;
}

std::string frame_file_name(int frame) {
  return fmt::format("frame_{:04d}.obj", frame);
}

std::string picture_file_name(int frame) {
  return fmt::format("frame_{:04d}.png", frame);
}

std::size_t intact_triangle_count(const Model& model, const State& state) {
  std::size_t n = 0;
  for (std::size_t t = 0; t < model.triangles.size() / 3; ++t)
    n += triangle_intact(model, state, t);
  return n;
}

void write_obj(const std::string& path, const Model& m, const State& s) {
  const std::size_t n = m.particle_count, tris = m.triangles.size() / 3;
  // Smooth normals: area-weighted sums of the intact faces' normals (the cross product's length
  // is twice the area, so summing cross products weights by area).
  std::vector<double> nx(n, 0.0), ny(n, 0.0), nz(n, 0.0);
  std::vector<bool> intact(tris);
  for (std::size_t t = 0; t < tris; ++t) {
    intact[t] = triangle_intact(m, s, t);
    if (!intact[t]) continue;
    const std::int32_t a = m.triangles[3 * t], b = m.triangles[3 * t + 1],
                       c = m.triangles[3 * t + 2];
    const double ex = s.x[b] - s.x[a], ey = s.y[b] - s.y[a], ez = s.z[b] - s.z[a];
    const double fx = s.x[c] - s.x[a], fy = s.y[c] - s.y[a], fz = s.z[c] - s.z[a];
    const double cx = ey * fz - ez * fy, cy = ez * fx - ex * fz, cz = ex * fy - ey * fx;
    for (std::int32_t v : {a, b, c}) nx[v] += cx, ny[v] += cy, nz[v] += cz;
  }
  fmt::memory_buffer out;
  fmt::format_to(std::back_inserter(out), "# drape frame: {} particles, {} faces\n", n, tris);
  for (std::size_t i = 0; i < n; ++i)
    fmt::format_to(std::back_inserter(out), "v {:.9g} {:.9g} {:.9g}\n", s.x[i], s.y[i], s.z[i]);
  for (std::size_t i = 0; i < n; ++i) {
    const double len = std::sqrt(nx[i] * nx[i] + ny[i] * ny[i] + nz[i] * nz[i]);
    const double inv = len > 0.0 ? 1.0 / len : 0.0;
    fmt::format_to(std::back_inserter(out), "vn {:.6f} {:.6f} {:.6f}\n", nx[i] * inv,
                   len > 0.0 ? ny[i] * inv : 1.0, nz[i] * inv);
  }
  for (std::size_t i = 0; i < n; ++i)
    fmt::format_to(std::back_inserter(out), "vt {:.6f} {:.6f}\n", m.u[i], m.v[i]);
  for (std::size_t t = 0; t < tris; ++t) {
    if (!intact[t]) continue;
    const std::int32_t a = m.triangles[3 * t] + 1, b = m.triangles[3 * t + 1] + 1,
                       c = m.triangles[3 * t + 2] + 1;
    fmt::format_to(std::back_inserter(out), "f {0}/{0}/{0} {1}/{1}/{1} {2}/{2}/{2}\n", a, b, c);
  }
  // Written beside the target and renamed, so a stopped run never leaves half a frame; a failed
  // write removes its partial file.
  const std::string tmp = path + ".part";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f)
    throw Error(ErrorKind::kIo, fmt::format("{}: cannot write: {}", tmp, std::strerror(errno)));
  bool ok = std::fwrite(out.data(), 1, out.size(), f) == out.size();
  int error = ok ? 0 : errno;
  if (std::fclose(f) != 0 && ok) ok = false, error = errno;
  if (!ok) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw Error(ErrorKind::kIo, fmt::format("{}: write failed: {}", path, std::strerror(error)));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw Error(ErrorKind::kIo, fmt::format("{}: cannot replace it: {}", path, ec.message()));
  }
}

const char* StatsWriter::header() {
  return "frame,time,kinetic,potential,elastic,total,max_strain,broken_springs,pieces,"
         "collider_penetrations,self_intersections,cg_iterations,cg_residual,step_ms,"
         "solver_converged";
}

CsvFile::CsvFile(const std::string& path, const char* header) : path_(path) {
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_)
    throw Error(ErrorKind::kIo, fmt::format("{}: cannot write: {}", path, std::strerror(errno)));
  fmt::print(file_, "{}\n", header);
  flush();
}

namespace {

// The header and the rows of a resumed run's file that its checkpoint covers (field `column`, a
// frame number, at most `last_frame`). `rows` counts them; `one_per_frame`: they must be the
// frames 0, 1, ... in order. Throws Error(kInput) when the file is missing, another file, or
// holds other rows than the checkpoint needs: then the folder is not the checkpoint's.
std::string kept_rows(const std::string& path, const char* header, const CsvFile::Resume& r) {
  const auto refuse = [&](const std::string& what) {
    throw Error(ErrorKind::kInput,
                fmt::format("{}: {}, where the checkpoint (frame {}) needs {} row{}{}: the "
                            "folder is not the one the checkpoint was written in (a file was "
                            "deleted, cut or replaced, or the checkpoint comes from another run), "
                            "so it cannot be resumed",
                            path, what, r.last_frame, r.rows, r.rows == 1 ? "" : "s",
                            r.one_per_frame ? fmt::format(" (frames 0 to {})", r.last_frame)
                                            : std::string()));
  };
  std::ifstream in(path);
  if (!in) refuse("missing");
  std::string kept = std::string(header) + "\n", line;
  if (!std::getline(in, line) || line != header)
    throw Error(ErrorKind::kInput, fmt::format("{}: not the file this run wrote (its header is "
                                               "'{}'); move it away to resume",
                                               path, line));
  std::size_t count = 0;
  while (std::getline(in, line)) {
    std::size_t at = 0;  // where field `column` starts
    for (int c = 0; c < r.column && at < line.size(); ++c) {
      const std::size_t comma = line.find(',', at);
      at = comma == std::string::npos ? line.size() : comma + 1;
    }
    if (at >= line.size()) break;
    char* end = nullptr;
    const long frame = std::strtol(line.c_str() + at, &end, 10);
    if (end == line.c_str() + at || frame > r.last_frame) break;  // a cut-off or later row
    if (r.one_per_frame && frame != long(count))
      refuse(fmt::format("has frame {} in row {}", frame, count + 1));
    kept += line + "\n";
    ++count;
  }
  if (count != r.rows)
    refuse(count == 0 ? std::string("has no rows up to that frame")
                      : fmt::format("has {} row{} up to that frame", count, count == 1 ? "" : "s"));
  return kept;
}

}  // namespace

void CsvFile::check_resumable(const std::string& path, const char* header, const Resume& r) {
  (void)kept_rows(path, header, r);
}

CsvFile::CsvFile(const std::string& path, const char* header, const Resume& r) : path_(path) {
  const std::string kept = kept_rows(path, header, r);
  // The kept rows go to a new file renamed over the old one, so a kill here loses nothing.
  const std::string part = path + ".part";
  std::FILE* f = std::fopen(part.c_str(), "wb");
  const bool wrote = f && std::fputs(kept.c_str(), f) >= 0;
  const bool closed = f && std::fclose(f) == 0;
  std::error_code ec;
  if (wrote && closed) std::filesystem::rename(part, path, ec);
  if (!wrote || !closed || ec) {
    std::filesystem::remove(part, ec);
    throw Error(ErrorKind::kIo, fmt::format("{}: cannot rewrite for the resumed run", path));
  }
  file_ = std::fopen(path.c_str(), "ab");
  if (!file_)
    throw Error(ErrorKind::kIo, fmt::format("{}: cannot write: {}", path, std::strerror(errno)));
}

CsvFile::~CsvFile() {
  if (file_) std::fclose(file_);
}

void CsvFile::flush() {
  if (std::fflush(file_) != 0)
    throw Error(ErrorKind::kIo, fmt::format("{}: write failed: {}", path_, std::strerror(errno)));
}

void StatsWriter::write(const FrameStats& s) {
  fmt::print(csv_.file(),
             "{},{:.6f},{:.9g},{:.9g},{:.9g},{:.9g},{:.6g},{},{},{},{},{},{:.3g},{:.3f},{}\n",
             s.frame, s.time, s.kinetic, s.potential, s.elastic, s.total, s.max_strain,
             s.broken_springs, s.pieces, s.collider_penetrations, s.self_intersections,
             s.solver_iterations, s.solver_residual, s.step_ms, s.solver_converged ? 1 : 0);
  csv_.flush();
}

std::string ReactionsWriter::header(const std::vector<std::string>& names) {
  std::string h = "frame,time";
  for (const std::string& n : names) h += fmt::format(",{0}_x,{0}_y,{0}_z", n);
  return h;
}

void ReactionsWriter::write(int frame, double time, const Reactions& r) {
  std::string row = fmt::format("{},{:.6f}", frame, time);
  for (const Vec3& f : r.force) row += fmt::format(",{:.9g},{:.9g},{:.9g}", f.x(), f.y(), f.z());
  row += '\n';
  std::fputs(row.c_str(), csv_.file());
  csv_.flush();
}

const char* TearWriter::header() {
  return "time,frame,particle_a,particle_b,x,y,z,load,force,piece_a,piece_b";
}

void TearWriter::write(const std::vector<TearEvent>& tears) {
  for (; written_ < tears.size(); ++written_) {
    const TearEvent& t = tears[written_];
    fmt::print(csv_.file(), "{:.6f},{},{},{},{:.9g},{:.9g},{:.9g},{:.6g},{:.6g},{},{}\n", t.time,
               t.frame, t.a, t.b, t.position.x(), t.position.y(), t.position.z(), t.load, t.force,
               t.piece_a, t.piece_b);
  }
  csv_.flush();
}

}  // namespace drape
