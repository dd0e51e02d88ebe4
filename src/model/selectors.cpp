#include "model/selectors.h"

#include <fmt/format.h>
#include <charconv>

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

}  // namespace

Selection resolve_selector(const std::string& selector, int nu, int nv, std::size_t count) {
  Selection s;
  const std::size_t colon = selector.find(':');
  const std::string kind = selector.substr(0, colon);
  const std::string arg = colon == std::string::npos ? "" : selector.substr(colon + 1);
  const bool grid = nu > 0;
  auto add_row = [&](long j) {
    for (int i = 0; i < nu; ++i) s.particles.push_back(std::int32_t(j * nu + i));
  };
  auto add_col = [&](long i) {
    for (int j = 0; j < nv; ++j) s.particles.push_back(std::int32_t(j * nu + i));
  };
  // count == 0: a mesh whose size is not known yet; only the syntax can be checked.
  const bool unknown_count = count == 0;
  if (kind == "all" && arg.empty()) {
    for (std::size_t i = 0; i < count; ++i) s.particles.push_back(std::int32_t(i));
  } else if (kind == "index") {
    long i = 0;
    if (unknown_count) {
      if (!parse_index(arg, 1L << 40, i))
        s.error = fmt::format("'{}': index must be an integer", selector);
    } else if (!parse_index(arg, long(count), i))
      s.error = fmt::format("'{}': index must be an integer in [0, {}) (or negative from the end)",
                            selector, count);
    else
      s.particles.push_back(std::int32_t(i));
  } else if ((kind == "row" || kind == "col" || kind == "corner" || kind == "edge") && !grid) {
    s.error =
        fmt::format("'{}' needs a grid cloth; a mesh cloth takes 'index:N' or 'all'", selector);
  } else if (kind == "row" || kind == "col") {
    const long extent = kind == "row" ? nv : nu;
    long k = 0;
    if (!parse_index(arg, extent, k))
      s.error = fmt::format("'{}': {} must be an integer in [0, {})", selector, kind, extent);
    else if (kind == "row")
      add_row(k);
    else
      add_col(k);
  } else if (kind == "corner") {
    const long last_i = nu - 1, last_j = nv - 1;
    long i = -1, j = -1;
    if (arg == "top-left")
      i = 0, j = 0;
    else if (arg == "top-right")
      i = last_i, j = 0;
    else if (arg == "bottom-left")
      i = 0, j = last_j;
    else if (arg == "bottom-right")
      i = last_i, j = last_j;
    if (i < 0)
      s.error = fmt::format("'{}': corner must be top-left, top-right, bottom-left or bottom-right",
                            selector);
    else
      s.particles.push_back(std::int32_t(j * nu + i));
  } else if (kind == "edge") {
    if (arg == "top")
      add_row(0);
    else if (arg == "bottom")
      add_row(nv - 1);
    else if (arg == "left")
      add_col(0);
    else if (arg == "right")
      add_col(nu - 1);
    else
      s.error = fmt::format("'{}': edge must be top, bottom, left or right", selector);
  } else {
    s.error = fmt::format(
        "unknown selector '{}'; use all, index:N, row:N, col:N, corner:top-left|top-right|"
        "bottom-left|bottom-right or edge:top|bottom|left|right",
        selector);
  }
  return s;
}

}  // namespace drape::detail
