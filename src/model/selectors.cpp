#include "model/selectors.h"

#include <fmt/format.h>
#include <charconv>
#include <cmath>

namespace drape::detail {

namespace {

bool parse_index(const std::string& text, long extent, long& out) {
  long value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size()) return false;
  if (value < 0) value += extent;  // -1 is the last one
  out = value;
  return value >= 0 && value < extent;
}

// "a,b,c,..." -> exactly n finite numbers.
bool parse_numbers(const std::string& text, int n, double* out) {
  const char* p = text.data();
  const char* end = text.data() + text.size();
  for (int k = 0; k < n; ++k) {
    while (p < end && *p == ' ') ++p;
    const auto [next, ec] = std::from_chars(p, end, out[k]);
    if (ec != std::errc() || !std::isfinite(out[k])) return false;
    p = next;
    while (p < end && *p == ' ') ++p;
    if (k + 1 < n) {
      if (p == end || *p != ',') return false;
      ++p;
    }
  }
  return p == end;
}

// A selector split at its colon, and the cloth it selects on (see resolve_selector).
struct Request {
  const std::string& selector;
  std::string kind, arg;  // before and after the colon
  int nu, nv;
  std::size_t count;
};

void add_row(const Request& q, long j, Selection& s) {
  for (int i = 0; i < q.nu; ++i) s.particles.push_back(std::int32_t(j * q.nu + i));
}

void add_col(const Request& q, long i, Selection& s) {
  for (int j = 0; j < q.nv; ++j) s.particles.push_back(std::int32_t(j * q.nu + i));
}

void select_index(const Request& q, Selection& s) {
  long i = 0;
  if (q.count == 0) {  // a mesh whose size is not known yet; only the syntax can be checked
    if (!parse_index(q.arg, 1L << 40, i))
      s.error = fmt::format("'{}': index must be an integer", q.selector);
  } else if (!parse_index(q.arg, long(q.count), i))
    s.error = fmt::format("'{}': index must be an integer in [0, {}) (or negative from the end)",
                          q.selector, q.count);
  else
    s.particles.push_back(std::int32_t(i));
}

void select_box(const Request& q, Selection& s) {
  if (!parse_numbers(q.arg, 6, s.values) || s.values[0] > s.values[3] ||
      s.values[1] > s.values[4] || s.values[2] > s.values[5])
    s.error = fmt::format(
        "'{}': box needs x0,y0,z0,x1,y1,z1 in metres with x0 <= x1, y0 <= y1, "
        "z0 <= z1",
        q.selector);
  s.region = Selection::Region::kBox;
}

void select_ball(const Request& q, Selection& s) {
  if (!parse_numbers(q.arg, 4, s.values) || !(s.values[3] >= 0.0))
    s.error = fmt::format("'{}': ball needs x,y,z,r in metres with r >= 0", q.selector);
  s.region = Selection::Region::kBall;
}

// "row:N" or "col:N".
void select_line(const Request& q, Selection& s) {
  const bool row = q.kind == "row";
  const long extent = row ? q.nv : q.nu;
  long k = 0;
  if (!parse_index(q.arg, extent, k))
    s.error = fmt::format("'{}': {} must be an integer in [0, {})", q.selector, q.kind, extent);
  else if (row)
    add_row(q, k, s);
  else
    add_col(q, k, s);
}

void select_corner(const Request& q, Selection& s) {
  const long last_i = q.nu - 1, last_j = q.nv - 1;
  long i = -1, j = -1;
  if (q.arg == "top-left")
    i = 0, j = 0;
  else if (q.arg == "top-right")
    i = last_i, j = 0;
  else if (q.arg == "bottom-left")
    i = 0, j = last_j;
  else if (q.arg == "bottom-right")
    i = last_i, j = last_j;
  if (i < 0)
    s.error = fmt::format("'{}': corner must be top-left, top-right, bottom-left or bottom-right",
                          q.selector);
  else
    s.particles.push_back(std::int32_t(j * q.nu + i));
}

void select_edge(const Request& q, Selection& s) {
  if (q.arg == "top")
    add_row(q, 0, s);
  else if (q.arg == "bottom")
    add_row(q, q.nv - 1, s);
  else if (q.arg == "left")
    add_col(q, 0, s);
  else if (q.arg == "right")
    add_col(q, q.nu - 1, s);
  else
    s.error = fmt::format("'{}': edge must be top, bottom, left or right", q.selector);
}

}  // namespace

bool Selection::contains(double x, double y, double z) const {
  const double* v = values;
  if (region == Region::kBox)
    return x >= v[0] && x <= v[3] && y >= v[1] && y <= v[4] && z >= v[2] && z <= v[5];
  if (region == Region::kBall)
    return (x - v[0]) * (x - v[0]) + (y - v[1]) * (y - v[1]) + (z - v[2]) * (z - v[2]) <=
           v[3] * v[3];
  return false;
}

Selection resolve_selector(const std::string& selector, int nu, int nv, std::size_t count) {
  const std::size_t colon = selector.find(':');
  const Request q{selector,
                  selector.substr(0, colon),
                  colon == std::string::npos ? "" : selector.substr(colon + 1),
                  nu,
                  nv,
                  count};
  const std::string& kind = q.kind;
  Selection s;
  if (kind == "all" && q.arg.empty()) {
    for (std::size_t i = 0; i < count; ++i) s.particles.push_back(std::int32_t(i));
  } else if (kind == "index") {
    select_index(q, s);
  } else if (kind == "box") {
    select_box(q, s);
  } else if (kind == "ball") {
    select_ball(q, s);
  } else if ((kind == "row" || kind == "col" || kind == "corner" || kind == "edge") && nu <= 0) {
    s.error =
        fmt::format("'{}' needs a grid cloth; a mesh cloth takes 'index:N' or 'all'", selector);
  } else if (kind == "row" || kind == "col") {
    select_line(q, s);
  } else if (kind == "corner") {
    select_corner(q, s);
  } else if (kind == "edge") {
    select_edge(q, s);
  } else {
    s.error = fmt::format(
        "unknown selector '{}'; use all, index:N, row:N, col:N, corner:top-left|top-right|"
        "bottom-left|bottom-right, edge:top|bottom|left|right, box:x0,y0,z0,x1,y1,z1 or "
        "ball:x,y,z,r",
        selector);
  }
  return s;
}

}  // namespace drape::detail
