#include "io/toml_reader.h"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>

namespace drape::detail {

namespace {

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + cost});
      diagonal = above;
    }
  }
  return row[b.size()];
}

const char* type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a number";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::table:
      return "a table";
    default:
      return "a date or time";
  }
}

std::string format_number(double v) {
  return fmt::format("{:g}", v);
}

}  // namespace

std::string closest_match(std::string_view word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_distance = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const std::string& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d < best_distance) {
      best_distance = d;
      best = c;
    }
  }
  return best;
}

toml::table parse_toml(std::string_view text, const std::string& source) {
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw Error(ErrorKind::kInput, fmt::format("{}:{}:{}: {}", source, e.source().begin.line,
                                               e.source().begin.column, e.description()));
  }
}

std::string where(const toml::node& node, const std::string& fallback_source) {
  const toml::source_region& src = node.source();
  if (src.begin.line == 0) return fallback_source;
  const std::string path = src.path ? *src.path : fallback_source;
  if (path.starts_with("--set")) return path;  // an override has no useful line number
  return fmt::format("{}:{}:{}", path, src.begin.line, src.begin.column);
}

bool Range::contains(double v) const {
  if (infinity && v == INFINITY) return true;
  if (!std::isfinite(v)) return false;
  if (min_open ? v <= min : v < min) return false;
  if (max_open ? v >= max : v > max) return false;
  return true;
}

std::string Range::describe(double got) const {
  // Unbounded sides are still bounded at +-1e300; they are said when `got` passed them, so
  // that 1e308 is not told it "must be > 0".
  const bool past = std::isfinite(got) && (got > max || got < min) && std::abs(got) > 1e299;
  const bool has_min = min > -1e299 || past, has_max = max < 1e299 || past;
  std::string text;
  if (has_min && has_max)
    text = fmt::format("in {}{}, {}{}", min_open ? "(" : "[", format_number(min),
                       format_number(max), max_open ? ")" : "]");
  else if (has_min)
    text = fmt::format("{} {}", min_open ? ">" : ">=", format_number(min));
  else if (has_max)
    text = fmt::format("{} {}", max_open ? "<" : "<=", format_number(max));
  else
    text = "finite";
  if (infinity) return text + " or inf";
  if (!std::isfinite(got) && text != "finite") return "finite and " + text;
  return text;
}

TableReader::TableReader(const toml::table& table, std::string section, std::string source)
    : table_(table), section_(std::move(section)), source_(std::move(source)) {}

std::string TableReader::qualified(std::string_view key) const {
  return section_.empty() ? std::string(key) : fmt::format("{}.{}", section_, key);
}

void TableReader::fail(std::string_view key, const std::string& what) const {
  const toml::node* n = table_.get(key);
  const std::string at = n ? where(*n, source_) : where(table_, source_);
  throw Error(ErrorKind::kInput, fmt::format("{}: {}: {}", at, qualified(key), what));
}

const toml::node* TableReader::node(std::string_view key) {
  if (std::find(known_.begin(), known_.end(), key) == known_.end()) known_.emplace_back(key);
  return table_.get(key);
}

bool TableReader::has(std::string_view key) {
  return node(key) != nullptr;
}

double TableReader::number(const toml::node& n, std::string_view key, Range range) const {
  double v = 0.0;
  if (auto i = n.value_exact<int64_t>()) {
    v = double(*i);
  } else if (auto d = n.value_exact<double>()) {
    v = *d;
  } else {
    fail(key, fmt::format("expected a number, got {}", type_name(n)));
  }
  if (!range.contains(v))
    fail(key, fmt::format("must be {} (got {})", range.describe(v), format_number(v)));
  return v;
}

void TableReader::read(std::string_view key, double& out, Range range) {
  if (const toml::node* n = node(key)) out = number(*n, key, range);
}

void TableReader::read(std::string_view key, int& out, Range range) {
  const toml::node* n = node(key);
  if (!n) return;
  const auto i = n->value_exact<int64_t>();
  if (!i) fail(key, fmt::format("expected an integer, got {}", type_name(*n)));
  if (!range.contains(double(*i)))
    fail(key, fmt::format("must be {} (got {})", range.describe(double(*i)), *i));
  out = int(*i);
}

void TableReader::read(std::string_view key, bool& out) {
  const toml::node* n = node(key);
  if (!n) return;
  const auto b = n->value_exact<bool>();
  if (!b) fail(key, fmt::format("expected true or false, got {}", type_name(*n)));
  out = *b;
}

void TableReader::read(std::string_view key, std::string& out,
                       const std::vector<std::string>& allowed) {
  const toml::node* n = node(key);
  if (!n) return;
  const auto s = n->value_exact<std::string>();
  if (!s) fail(key, fmt::format("expected a string, got {}", type_name(*n)));
  if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), *s) == allowed.end()) {
    std::string list;
    for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
    const std::string near = closest_match(*s, allowed);
    fail(key, fmt::format("unknown value '{}'{}; expected one of: {}", *s,
                          near.empty() ? "" : fmt::format(" (did you mean '{}'?)", near), list));
  }
  out = *s;
}

void TableReader::read(std::string_view key, Vec3& out, bool nonzero) {
  const toml::node* n = node(key);
  if (!n) return;
  const toml::array* a = n->as_array();
  if (!a || a->size() != 3) fail(key, "expected an array of 3 numbers, e.g. [0.0, 1.0, 0.0]");
  for (int i = 0; i < 3; ++i) out[i] = number(*a->get(i), key, {});
  if (nonzero && out.norm() < 1e-12) fail(key, "must not be the zero vector");
}

void TableReader::read_pair(std::string_view key, double& first, double& second, Range range) {
  const toml::node* n = node(key);
  if (!n) return;
  const toml::array* a = n->as_array();
  if (!a || a->size() != 2) fail(key, "expected an array of 2 numbers, e.g. [1.0, 1.0]");
  first = number(*a->get(0), key, range);
  second = number(*a->get(1), key, range);
}

void TableReader::read_pair(std::string_view key, int& first, int& second, Range range) {
  const toml::node* n = node(key);
  if (!n) return;
  const toml::array* a = n->as_array();
  if (!a || a->size() != 2) fail(key, "expected an array of 2 integers, e.g. [70, 70]");
  int values[2];
  for (int i = 0; i < 2; ++i) {
    const auto v = a->get(i)->value_exact<int64_t>();
    if (!v) fail(key, fmt::format("expected integers, got {}", type_name(*a->get(i))));
    if (!range.contains(double(*v)))
      fail(key, fmt::format("must be {} (got {})", range.describe(double(*v)), *v));
    values[i] = int(*v);
  }
  first = values[0];
  second = values[1];
}

void TableReader::read_points(std::string_view key, std::vector<std::array<double, 2>>& out,
                              std::size_t at_least) {
  const toml::node* n = node(key);
  if (!n) return;
  const toml::array* a = n->as_array();
  const std::string example = "e.g. [[-0.5, -0.1], [0.5, -0.1], [0.5, 0.1], [-0.5, 0.1]]";
  if (!a || a->size() < at_least)
    fail(key, fmt::format("expected an array of at least {} [u, v] points, {}", at_least, example));
  out.clear();
  for (const toml::node& e : *a) {
    const toml::array* p = e.as_array();
    if (!p || p->size() != 2) fail(key, fmt::format("each point is [u, v], {}", example));
    out.push_back({number(*p->get(0), key, {}), number(*p->get(1), key, {})});
  }
}

void TableReader::read_strings(std::string_view key, std::vector<std::string>& out) {
  const toml::node* n = node(key);
  if (!n) return;
  out.clear();
  if (auto s = n->value_exact<std::string>()) {
    out.push_back(*s);
    return;
  }
  const toml::array* a = n->as_array();
  if (!a || a->empty()) fail(key, "expected a string or a non-empty array of strings");
  for (const toml::node& e : *a) {
    const auto s = e.value_exact<std::string>();
    if (!s) fail(key, fmt::format("expected strings, got {}", type_name(e)));
    out.push_back(*s);
  }
}

void TableReader::finish() const {
  for (const auto& [key, value] : table_) {
    const std::string_view k = key.str();
    if (std::find(known_.begin(), known_.end(), k) != known_.end()) continue;
    const std::string near = closest_match(k, known_);
    std::string allowed;
    for (const std::string& a : known_) allowed += (allowed.empty() ? "" : ", ") + a;
    // The key's own position (toml++ records it), not its value's.
    const toml::source_region& at = key.source();
    const std::string path = at.path ? *at.path : source_;
    const std::string place = at.begin.line == 0 ? where(value, source_)
                              : path.starts_with("--set")
                                  ? path
                                  : fmt::format("{}:{}:{}", path, at.begin.line, at.begin.column);
    throw Error(ErrorKind::kInput,
                fmt::format("{}: unknown key '{}'{}{}", place, qualified(k),
                            near.empty() ? "" : fmt::format(" (did you mean '{}'?)", near),
                            allowed.empty() ? "" : fmt::format("; known keys: {}", allowed)));
  }
}

}  // namespace drape::detail
