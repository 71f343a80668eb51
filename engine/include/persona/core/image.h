#pragma once
// A plain 8-bit RGB image (row-major, top row first), so that public headers need no
// image library. Reading and writing go through OpenCV inside the engine.
#include <cstdint>
#include <filesystem>
#include <vector>

namespace persona {

struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  // width * height * 3

  bool empty() const { return width == 0 || height == 0; }
  std::uint8_t* pixel(int x, int y) {
    return rgb.data() + (static_cast<std::size_t>(y) * width + x) * 3;
  }
  const std::uint8_t* pixel(int x, int y) const {
    return rgb.data() + (static_cast<std::size_t>(y) * width + x) * 3;
  }
};

// PNG/JPEG via OpenCV. IoError/FormatError naming the file when it cannot be decoded.
RgbImage readImage(const std::filesystem::path& path);
// Width and height; the image is decoded in full, which also proves it is readable
// (FormatError naming the file otherwise).
void readImageSize(const std::filesystem::path& path, int& width, int& height);
// Atomic write; compression 0-9 for PNG (1 is fast, 9 small).
void writePng(const std::filesystem::path& path, const RgbImage& image, int compression = 3);

}  // namespace persona
