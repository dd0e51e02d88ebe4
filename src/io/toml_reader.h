// Typed, validated reads from one TOML table, with messages that name file:line:column and the
// key. Every key a section reads is remembered, so `finish()` can reject the keys it never read
// and suggest the nearest known one for a misspelling.
#pragma once

#include <drape/error.h>
#include <drape/settings.h>

#include <toml++/toml.h>
#include <array>
#include <string>
#include <string_view>
#include <vector>

namespace drape::detail {

// The closest candidate within edit distance 2 (or a third of the word), or "".
std::string closest_match(std::string_view word, const std::vector<std::string>& candidates);

// Parses TOML text; a syntax error becomes Error(kInput) "source:line:col: what".
toml::table parse_toml(std::string_view text, const std::string& source);

// "file:line:col" of a node, or just the file when toml++ has no position for it.
std::string where(const toml::node& node, const std::string& fallback_source);

// Accepted ranges for numbers.
struct Range {
  double min = -1e300, max = 1e300;
  bool min_open = false, max_open = false;  // open: the bound itself is not allowed
  bool infinity = false;                    // +inf is also accepted
  static Range positive() { return {0.0, 1e300, true, false}; }
  static Range non_negative() { return {0.0, 1e300, false, false}; }
  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Range non_negative_or_inf() { return {0.0, 1e300, false, false, true}; }
  bool contains(double v) const;
  // "> 0", "in [1, 100]", ">= 0 or inf"; the implicit +-1e300 bounds too when `got` is past
  // them.
  std::string describe(double got = 0.0) const;
};

class TableReader {
 public:
  // `section` names the table in messages: "simulation", "collider[1]".
  TableReader(const toml::table& table, std::string section, std::string source);

  bool has(std::string_view key);  // also marks the key as known
  void read(std::string_view key, double& out, Range range = {});
  void read(std::string_view key, int& out, Range range = {});
  void read(std::string_view key, bool& out);
  void read(std::string_view key, std::string& out, const std::vector<std::string>& allowed = {});
  void read(std::string_view key, Vec3& out, bool nonzero = false);
  void read_pair(std::string_view key, double& first, double& second, Range range = {});
  void read_pair(std::string_view key, int& first, int& second, Range range = {});
  // An array of [u, v] number pairs, at least `at_least` of them.
  void read_points(std::string_view key, std::vector<std::array<double, 2>>& out,
                   std::size_t at_least);
  // A string or an array of strings.
  void read_strings(std::string_view key, std::vector<std::string>& out);

  // Throws for any key that was never read.
  void finish() const;

  // An error located at `key` (or at the table when the key is absent).
  [[noreturn]] void fail(std::string_view key, const std::string& what) const;
  const std::string& section() const { return section_; }

 private:
  const toml::node* node(std::string_view key);
  std::string qualified(std::string_view key) const;
  double number(const toml::node& n, std::string_view key, Range range) const;

  const toml::table& table_;
  std::string section_;
  std::string source_;
  std::vector<std::string> known_;
};

}  // namespace drape::detail
