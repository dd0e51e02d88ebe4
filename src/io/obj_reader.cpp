#include "io/obj_reader.h"

#include <drape/error.h>

#include <fmt/format.h>
#include <tiny_obj_loader.h>
#include <algorithm>
#include <array>
#include <cfenv>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <istream>
#include <streambuf>
#include <string_view>
#include <vector>

namespace drape::detail {

namespace {

// tinyobjloader reads a number it cannot parse ("NaN", "1e999") as 0 and only warns about an
// index past its list, then hands that index on; so the text is checked here first, line by
// line, with the line in every message.

constexpr std::string_view kBlank = " \t\r";

// The line's words, split at blanks.
std::vector<std::string_view> words(std::string_view line) {
  std::vector<std::string_view> out;
  for (std::size_t at = line.find_first_not_of(kBlank); at != std::string_view::npos;) {
    const std::size_t end = std::min(line.find_first_of(kBlank, at), line.size());
    out.push_back(line.substr(at, end - at));
    at = line.find_first_not_of(kBlank, end);
  }
  return out;
}

// The whole word as a number; false (and `value` untouched) when it is not one. "1e999" reads
// as inf, so that it fails the range check with its value.
bool number(std::string_view word, double& value) {
  if (word.starts_with('+')) word.remove_prefix(1);
  const char* end = word.data() + word.size();
  const auto [ptr, ec] = std::from_chars(word.data(), end, value);
  if (ec == std::errc::result_out_of_range && ptr == end) {
    value = word.starts_with('-') ? -INFINITY : INFINITY;
    return true;
  }
  return ec == std::errc() && ptr == end;
}

struct Counts {
  long v = 0, vt = 0, vn = 0;
};

// The stream's lines, read in chunks: one chunk and one line are held, never the whole text.
// Refuses (Error(kInput), naming the line) a NUL byte and a line past kMaxObjLine, where they
// start: what has them is binary data (an image, a disk image, a sparse file), not OBJ text.
class LineReader {
 public:
  LineReader(std::istream& in, const std::string& who) : in_(in), who_(who), chunk_(kChunk) {}

  // The next line, without its '\n'; false at the end. The view lasts until the next call.
  bool next(std::string_view& line) {
    line_.clear();
    bool started = false;
    for (;;) {
      if (at_ == end_ && !fill()) break;
      const char* begin = chunk_.data() + at_;
      const std::size_t left = end_ - at_;
      const auto* newline = static_cast<const char*>(std::memchr(begin, '\n', left));
      const std::size_t take = newline ? std::size_t(newline - begin) : left;
      check(begin, take);
      at_ += take + (newline ? 1 : 0), bytes_ += take + (newline ? 1 : 0), started = true;
      if (newline && line_.empty()) {  // the whole line is in the chunk
        line = std::string_view(begin, take);
        ++number_;
        return true;
      }
      line_.append(begin, take);
      if (newline) break;
    }
    if (!started) return false;
    line = line_;
    ++number_;
    return true;
  }
  std::size_t number() const { return number_; }   // of the last line given
  std::uintmax_t bytes() const { return bytes_; }  // read so far

 private:
  static constexpr std::size_t kChunk = std::size_t(1) << 16;

  bool fill() {
    in_.read(chunk_.data(), std::streamsize(chunk_.size()));
    at_ = 0, end_ = std::size_t(in_.gcount());
    if (in_.bad()) throw Error(ErrorKind::kIo, fmt::format("{}: cannot read the file", who_));
    return end_ > 0;
  }
  // A piece of the line being read: no NUL byte, and the line not too long.
  void check(const char* piece, std::size_t size) const {
    if (std::memchr(piece, '\0', size))
      throw Error(ErrorKind::kInput, fmt::format("{}:{}: a NUL byte: this is binary data, not "
                                                 "OBJ text",
                                                 who_, number_ + 1));
    if (line_.size() + size > kMaxObjLine)
      throw Error(ErrorKind::kInput,
                  fmt::format("{}:{}: a line longer than {} MiB: this is not OBJ text", who_,
                              number_ + 1, kMaxObjLine >> 20));
  }

  std::istream& in_;
  const std::string& who_;
  std::vector<char> chunk_;
  std::size_t at_ = 0, end_ = 0, number_ = 0;
  std::uintmax_t bytes_ = 0;
  std::string line_;  // a line that spans chunks
};

// Back to the stream's start for the next pass.
void rewind(std::istream& in, const std::string& who) {
  in.clear();
  in.seekg(0);
  if (!in) throw Error(ErrorKind::kIo, fmt::format("{}: cannot read the file again", who));
}

// The lists `f` lines index into, counted over the whole file (a positive index may refer to an
// element written later; tinyobjloader allows it). A file with no vertex in its first
// kObjVertexWithin bytes is refused there.
Counts count_elements(std::istream& in, const std::string& who) {
  Counts n;
  LineReader lines(in, who);
  for (std::string_view line; lines.next(line);) {
    const std::vector<std::string_view> w = words(line);
    if (n.v == 0 && lines.bytes() > kObjVertexWithin)
      throw Error(ErrorKind::kInput,
                  fmt::format("{}:{}: no vertex (v x y z) in the first {} MiB: this is not an "
                              "OBJ mesh",
                              who, lines.number(), kObjVertexWithin >> 20));
    if (w.empty()) continue;
    n.v += w[0] == "v";
    n.vt += w[0] == "vt";
    n.vn += w[0] == "vn";
  }
  return n;
}

// A vertex coordinate beyond this (in metres, as written) is a unit mix-up or garbage: a
// kilometre-wide collider has no place beside a cloth, and squares of 1e300 overflow.
constexpr double kMaxCoordinate = 1e6;

// "file:line", formatted only for a message.
struct Where {
  const std::string& who;
  std::size_t line;
};

}  // namespace
}  // namespace drape::detail

template <>
struct fmt::formatter<drape::detail::Where> : fmt::formatter<std::string_view> {
  auto format(const drape::detail::Where& w, fmt::format_context& ctx) const {
    return fmt::format_to(ctx.out(), "{}:{}", w.who, w.line);
  }
};

namespace drape::detail {
namespace {

void check_numbers(const std::vector<std::string_view>& w, std::size_t need, std::size_t check,
                   const char* what, const char* unit, const Where& where) {
  if (w.size() < need + 1)
    throw Error(ErrorKind::kInput,
                fmt::format("{}: {} needs {} numbers, got {}", where, what, need, w.size() - 1));
  for (std::size_t k = 1; k < w.size() && k <= check; ++k) {
    double x = 0.0;
    if (!number(w[k], x))
      throw Error(ErrorKind::kInput,
                  fmt::format("{}: {}: '{}' is not a number", where, what, w[k]));
    if (!std::isfinite(x) || std::abs(x) > kMaxCoordinate)
      throw Error(ErrorKind::kInput,
                  fmt::format("{}: {}: '{}' is not a finite number in [-{:g}, {:g}]{}", where, what,
                              w[k], kMaxCoordinate, kMaxCoordinate, unit));
  }
}

// One index of a face corner ("3", "-1"), checked against its list: `seen` elements so far
// (for relative indices), `total` in the file.
void check_index(std::string_view word, std::string_view corner, long seen, long total,
                 const char* list, const Where& where) {
  long i = 0;
  const char* end = word.data() + word.size();
  const auto [ptr, ec] = std::from_chars(word.data(), end, i);
  if (ec != std::errc() || ptr != end || i == 0)
    throw Error(ErrorKind::kInput,
                fmt::format("{}: face corner '{}': '{}' is not a {} index (1, 2, ... or -1, "
                            "-2, ... counting back)",
                            where, corner, word, list));
  if (i > 0 ? i > total : -i > seen)
    throw Error(
        ErrorKind::kInput,
        fmt::format("{}: face corner '{}' refers to {} {}, but {} {} written{}", where, corner,
                    list, i, i > 0 ? total : seen, (i > 0 ? total : seen) == 1 ? "is" : "are",
                    i > 0 ? " in the file" : " before this line"));
}

// Floating-point traps off while numbers are checked: parsing "1e999" overflows, and the tests
// trap on overflow (tests/test_main.cpp). Restored, flags cleared, however the check ends.
class NoFloatingPointTraps {
 public:
  NoFloatingPointTraps() : traps_(fedisableexcept(FE_ALL_EXCEPT)) {}
  ~NoFloatingPointTraps() {
    std::feclearexcept(FE_ALL_EXCEPT);
    if (traps_ > 0) feenableexcept(traps_);
  }
  NoFloatingPointTraps(const NoFloatingPointTraps&) = delete;
  NoFloatingPointTraps& operator=(const NoFloatingPointTraps&) = delete;

 private:
  int traps_;
};

void check_obj_text(std::istream& in, const std::string& who, const Counts& total) {
  const NoFloatingPointTraps no_traps;
  Counts seen;
  LineReader lines(in, who);
  for (std::string_view line; lines.next(line);) {
    const std::vector<std::string_view> w = words(line);
    if (w.empty()) continue;
    const Where where{who, lines.number()};
    if (w[0] == "v") {
      check_numbers(w, 3, 3, "vertex (v x y z)", " (coordinates are metres)", where);
      ++seen.v;
    } else if (w[0] == "vt") {
      check_numbers(w, 1, 3, "texture coordinate (vt u v)", "", where);
      ++seen.vt;
    } else if (w[0] == "vn") {
      check_numbers(w, 3, 3, "normal (vn x y z)", "", where);
      ++seen.vn;
    } else if (w[0] == "f") {
      for (std::size_t k = 1; k < w.size(); ++k) {
        const std::string_view corner = w[k];
        std::array<std::string_view, 3> part;  // v / vt / vn
        std::size_t n = 0;
        for (std::size_t from = 0; n < 3;) {
          const std::size_t slash = corner.find('/', from);
          part[n++] = corner.substr(from, slash == std::string_view::npos ? slash : slash - from);
          if (slash == std::string_view::npos) break;
          from = slash + 1;
          if (n == 3)
            throw Error(ErrorKind::kInput,
                        fmt::format("{}: face corner '{}': expected v, v/vt, v//vn or v/vt/vn",
                                    where, corner));
        }
        check_index(part[0], corner, seen.v, total.v, "vertex", where);
        if (n > 1 && !part[1].empty())
          check_index(part[1], corner, seen.vt, total.vt, "texture coordinate", where);
        if (n > 2 && !part[2].empty())
          check_index(part[2], corner, seen.vn, total.vn, "normal", where);
      }
    }
  }
}

// A read-only stream over text in memory (std::spanstream is C++23), with the rewind the passes
// need.
class TextBuffer : public std::streambuf {
 public:
  explicit TextBuffer(std::string_view text) {
    char* begin = const_cast<char*>(text.data());  // only read: there is no put area
    setg(begin, begin, begin + text.size());
  }

 protected:
  pos_type seekpos(pos_type pos, std::ios_base::openmode) override {
    if (pos != pos_type(0)) return pos_type(off_type(-1));
    setg(eback(), eback(), egptr());
    return pos;
  }
};

[[noreturn]] void too_large(const std::string& who, std::uintmax_t bytes) {
  throw Error(ErrorKind::kInput,
              fmt::format("{}: {:.3g} GiB, past the {} GiB limit of an OBJ mesh (is it an OBJ "
                          "file?)",
                          who, double(bytes) / double(1u << 30), kMaxObjBytes >> 30));
}

// Three passes over the stream: the lists' lengths, the check of every line, then
// tinyobjloader's parse.
TriangleMesh parse_stream(std::istream& stream, const std::string& who) {
  const Counts total = count_elements(stream, who);
  rewind(stream, who);
  check_obj_text(stream, who, total);
  rewind(stream, who);
  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> materials;
  std::string warn, err;
  // No material reader: a cloth or collider mesh needs geometry only.
  const bool ok = tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &err, &stream, nullptr,
                                   /*triangulate=*/true);
  if (!ok || !err.empty())
    throw Error(ErrorKind::kInput, fmt::format("{}: not a valid OBJ mesh: {}", who, err));
  TriangleMesh mesh;
  const std::size_t n = attrib.vertices.size() / 3;
  if (n == 0) throw Error(ErrorKind::kInput, fmt::format("{}: the OBJ mesh has no vertices", who));
  mesh.positions.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    mesh.positions[i] =
        Vec3(attrib.vertices[3 * i], attrib.vertices[3 * i + 1], attrib.vertices[3 * i + 2]);
  mesh.u.assign(n, 0.0);
  mesh.v.assign(n, 0.0);
  std::vector<bool> has_uv(n, false);
  for (const tinyobj::shape_t& shape : shapes) {
    for (const tinyobj::index_t& index : shape.mesh.indices) {
      if (index.vertex_index < 0 || std::size_t(index.vertex_index) >= n)
        throw Error(ErrorKind::kInput, fmt::format("{}: a face refers to a missing vertex", who));
      mesh.triangles.push_back(index.vertex_index);
      const std::size_t vi = std::size_t(index.vertex_index);
      // Checked above; kept as a guard, since an index past the list would read past it.
      if (index.texcoord_index >= 0 &&
          2 * std::size_t(index.texcoord_index) + 1 >= attrib.texcoords.size())
        throw Error(ErrorKind::kInput,
                    fmt::format("{}: a face refers to a missing texture coordinate", who));
      if (index.texcoord_index >= 0 && !has_uv[vi]) {
        mesh.u[vi] = attrib.texcoords[2 * std::size_t(index.texcoord_index)];
        mesh.v[vi] = attrib.texcoords[2 * std::size_t(index.texcoord_index) + 1];
        has_uv[vi] = true;
      }
    }
  }
  mesh.texcoords = std::move(attrib.texcoords);
  return mesh;
}

}  // namespace

TriangleMesh parse_obj(std::string_view text, const std::string& who) {
  if (text.size() > kMaxObjBytes) too_large(who, text.size());
  TextBuffer buffer(text);
  std::istream stream(&buffer);
  return parse_stream(stream, who);
}

TriangleMesh read_obj_file(const std::string& path, const std::string& who) {
  std::error_code ec;
  const std::uintmax_t bytes = std::filesystem::file_size(path, ec);
  if (ec)
    throw Error(ErrorKind::kIo, fmt::format("{}: cannot read the file: {}", who, ec.message()));
  if (bytes > kMaxObjBytes) too_large(who, bytes);
  std::ifstream stream(path, std::ios::binary);
  if (!stream) throw Error(ErrorKind::kIo, fmt::format("{}: cannot read the file", who));
  return parse_stream(stream, who);
}

}  // namespace drape::detail
