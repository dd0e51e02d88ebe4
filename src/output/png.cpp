// PNG output through stb_image_write (Debian's libstb-dev), compiled here header-only.
#include <drape/error.h>
#include <drape/output.h>

#include <fmt/format.h>
#include <filesystem>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wdouble-promotion"
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_WRITE_STATIC
#include <stb/stb_image_write.h>
#pragma GCC diagnostic pop

namespace drape {

namespace {

// Written beside the target and renamed, so that a stopped run never leaves half a picture; a
// failed write removes its partial file.
void write_png(const std::string& path, int width, int height, int channels,
               const std::vector<std::uint8_t>& pixels) {
  if (width <= 0 || height <= 0 ||
      pixels.size() != std::size_t(width) * std::size_t(height) * std::size_t(channels))
    throw Error(ErrorKind::kIo, fmt::format("{}: bad image size {} x {}", path, width, height));
  const std::string tmp = path + ".part";
  stbi_write_png_compression_level = 5;  // of 9: a little larger, twice as fast as the default 8
  std::error_code ec, ignored;
  if (!stbi_write_png(tmp.c_str(), width, height, channels, pixels.data(), width * channels)) {
    std::filesystem::remove(tmp, ignored);  // no partial file left behind
    throw Error(ErrorKind::kIo, fmt::format("{}: cannot write the PNG", path));
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ignored);
    throw Error(ErrorKind::kIo, fmt::format("{}: cannot replace it: {}", path, ec.message()));
  }
}

}  // namespace

void write_png_gray(const std::string& path, int width, int height,
                    const std::vector<std::uint8_t>& pixels) {
  write_png(path, width, height, 1, pixels);
}

void write_png_rgb(const std::string& path, const Image& image) {
  write_png(path, image.width, image.height, 3, image.rgb);
}

}  // namespace drape
