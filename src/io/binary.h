// A byte buffer for checkpoints: scalars and arrays of trivially copyable values, appended in
// order and read back in the same order, every read bounds-checked (a truncated or corrupt
// file is an Error, never a read past the end). Native byte order: a checkpoint is for resuming
// on the machine that wrote it (the header says so, and a foreign one is refused).
#pragma once

#include <drape/error.h>
#include <drape/settings.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

namespace drape::detail {

class BinaryWriter {
 public:
  template <class T>
  void put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const std::uint8_t*>(&value);
    bytes_.insert(bytes_.end(), p, p + sizeof(T));
  }
  template <class T>
  void put(const std::vector<T>& values) {
    static_assert(std::is_trivially_copyable_v<T>);
    put(std::uint64_t(values.size()));
    const auto* p = reinterpret_cast<const std::uint8_t*>(values.data());
    bytes_.insert(bytes_.end(), p, p + values.size() * sizeof(T));
  }
  void put(const std::string& text) { put(std::vector<char>(text.begin(), text.end())); }
  void put(const Vec3& v) { put(v.x()), put(v.y()), put(v.z()); }
  void put(const std::vector<Vec3>& points) {
    put(std::uint64_t(points.size()));
    for (const Vec3& p : points) put(p);
  }
  const std::vector<std::uint8_t>& bytes() const { return bytes_; }

 private:
  std::vector<std::uint8_t> bytes_;
};

class BinaryReader {
 public:
  // `who` names the file in errors.
  BinaryReader(const std::uint8_t* data, std::size_t size, std::string who)
      : data_(data), size_(size), who_(std::move(who)) {}
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    T value;
    std::memcpy(&value, take(sizeof(T)), sizeof(T));
    return value;
  }
  template <class T>
  void get(T& value) {
    value = get<T>();
  }
  template <class T>
  void get(std::vector<T>& values) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto n = get<std::uint64_t>();
    if (n > (size_ - at_) / sizeof(T)) fail("an array runs past the end");
    values.resize(std::size_t(n));
    if (n) std::memcpy(values.data(), take(std::size_t(n) * sizeof(T)), std::size_t(n) * sizeof(T));
  }
  // An array that must have `count` items (the size of what it restores).
  template <class T>
  void get(std::vector<T>& values, std::size_t count, const char* what) {
    get(values);
    if (values.size() != count) fail(std::string(what) + " has the wrong size");
  }
  void get(Vec3& v) {
    const double x = get<double>(), y = get<double>(), z = get<double>();
    v = Vec3(x, y, z);
  }
  void get(std::vector<Vec3>& points) {
    const auto n = get<std::uint64_t>();
    if (n > (size_ - at_) / (3 * sizeof(double))) fail("an array runs past the end");
    points.resize(std::size_t(n));
    for (Vec3& p : points) get(p);
  }
  void get(std::string& text) {
    std::vector<char> chars;
    get(chars);
    text.assign(chars.begin(), chars.end());
  }
  bool done() const { return at_ == size_; }
  [[noreturn]] void fail(const std::string& what) const {
    throw Error(ErrorKind::kInput, who_ + ": not a valid checkpoint: " + what);
  }

 private:
  const std::uint8_t* take(std::size_t n) {
    if (n > size_ - at_) fail("it ends too soon (truncated)");
    const std::uint8_t* p = data_ + at_;
    at_ += n;
    return p;
  }
  const std::uint8_t* data_;
  std::size_t size_, at_ = 0;
  std::string who_;
};

}  // namespace drape::detail
