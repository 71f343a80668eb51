#include "persona/core/image.h"

#include <png.h>
#include <zlib.h>

#include <cctype>
#include <csetjmp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "core/opencv_image.h"
#include "persona/core/error.h"
#include "persona/core/files.h"

namespace persona {

namespace {
const char* signatureKind(const std::string& bytes) {
  if (bytes.rfind("\x89PNG\r\n\x1a\n", 0) == 0) return "PNG";
  if (bytes.rfind("\xff\xd8\xff", 0) == 0) return "JPEG";
  return nullptr;
}
// The extension promises a format; a .png whose bytes are a JPEG (or anything else) is a
// mislabelled file, refused rather than decoded by whatever OpenCV recognises.
void checkSignature(const std::filesystem::path& path, const std::string& bytes) {
  std::string ext = path.extension().string();
  for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  const char* expected = ext == ".png"                       ? "PNG"
                         : (ext == ".jpg" || ext == ".jpeg") ? "JPEG"
                                                             : nullptr;
  if (!expected) return;
  const char* found = signatureKind(bytes);
  if (!found || std::string(found) != expected)
    throw FormatError(std::string("cannot decode image: not a ") + expected + " file (" +
                          (found ? std::string("its bytes are a ") + found + " image"
                                 : std::string("no ") + expected + " signature") +
                          ")",
                      path);
}
}  // namespace

RgbImage readImage(const std::filesystem::path& path) {
  const std::string bytes = readBinaryFile(path);
  checkSignature(path, bytes);
  cv::Mat bgr;
  try {
    bgr = cv::imdecode(
        cv::Mat(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data())),
        cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    throw FormatError(std::string("cannot decode image: ") + e.what(), path);
  }
  if (bgr.empty()) throw FormatError("cannot decode image (corrupt or not PNG/JPEG)", path);
  RgbImage out;
  detail::copyBgrToRgb(bgr, out);
  return out;
}

void readImageSize(const std::filesystem::path& path, int& width, int& height) {
  // OpenCV has no header-only query; decoding also proves the file is readable.
  const RgbImage img = readImage(path);
  width = img.width;
  height = img.height;
}

namespace {
// PNG encoding through libpng directly: OpenCV's encoder leaves libpng's adaptive filter
// search on, which costs more than the compression itself (profiled: 28 % of `persona synth`).
// The SUB filter with zlib's run-length strategy is several times faster at the same size.
struct PngBuffer {
  std::string bytes;
  std::string error;
};
extern "C" void pngWrite(png_structp png, png_bytep data, png_size_t length) {
  static_cast<PngBuffer*>(png_get_io_ptr(png))
      ->bytes.append(reinterpret_cast<const char*>(data), length);
}
extern "C" void pngFlush(png_structp) {}
extern "C" void pngError(png_structp png, png_const_charp message) {
  static_cast<PngBuffer*>(png_get_error_ptr(png))->error = message;
  png_longjmp(png, 1);
}
extern "C" void pngWarning(png_structp, png_const_charp) {}

bool encodePng(const RgbImage& image, int compression, PngBuffer& out) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &out, pngError, pngWarning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    return false;
  }
  std::vector<png_bytep> rows(static_cast<std::size_t>(image.height));
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, &out, pngWrite, pngFlush);
  png_set_compression_level(png, compression);
  png_set_compression_strategy(png, Z_RLE);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width),
               static_cast<png_uint_32>(image.height), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  for (int y = 0; y < image.height; ++y)
    rows[static_cast<std::size_t>(y)] = const_cast<png_bytep>(image.pixel(0, y));
  png_set_rows(png, info, rows.data());
  png_write_png(png, info, PNG_TRANSFORM_IDENTITY, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}
}  // namespace

void writePng(const std::filesystem::path& path, const RgbImage& image, int compression) {
  if (image.empty() || image.rgb.size() != static_cast<std::size_t>(image.width) * image.height * 3)
    throw InvalidArgument("image buffer does not match its size", path);
  if (compression < 0 || compression > 9)
    throw InvalidArgument("PNG compression must be 0..9", path);
  PngBuffer buf;
  if (!encodePng(image, compression, buf))
    throw IoError("PNG encoding failed" + (buf.error.empty() ? std::string() : ": " + buf.error),
                  path);
  writeFileAtomic(path, buf.bytes);
}

}  // namespace persona
