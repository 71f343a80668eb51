#include "persona/core/image.h"

// Decoding and encoding with libpng and libjpeg directly: OpenCV's imgcodecs would load about
// 140 shared libraries (GDAL, OpenEXR, ...) at every start of every program (README,
// "Start-up time").
// clang-format off
#include <cstdio>  // jpeglib.h uses FILE and size_t without including them
#include <jpeglib.h>
// clang-format on
#include <png.h>
#include <zlib.h>

#include <cctype>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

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

namespace {
// PNG as OpenCV's IMREAD_COLOR reads it: 8 bits per channel (16-bit samples keep their high
// byte), palette and grey expanded to RGB, alpha dropped.
struct PngSource {
  const std::string& bytes;
  std::size_t at = 8;  // after the signature, checked by the caller
  std::string error;
};
extern "C" void pngRead(png_structp png, png_bytep data, png_size_t length) {
  auto* src = static_cast<PngSource*>(png_get_io_ptr(png));
  if (length > src->bytes.size() - src->at) png_error(png, "file truncated");
  std::memcpy(data, src->bytes.data() + src->at, length);
  src->at += length;
}
extern "C" void pngReadError(png_structp png, png_const_charp message) {
  static_cast<PngSource*>(png_get_error_ptr(png))->error = message;
  png_longjmp(png, 1);
}
extern "C" void pngReadWarning(png_structp, png_const_charp) {}

// False with src.error set when libpng refuses the data.
bool decodePng(PngSource& src, RgbImage& out) {
  png_structp png =
      png_create_read_struct(PNG_LIBPNG_VER_STRING, &src, pngReadError, pngReadWarning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    return false;
  }
  std::vector<png_bytep> rows;
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_set_read_fn(png, &src, pngRead);
  png_set_sig_bytes(png, 8);
  png_read_info(png, info);
  const png_uint_32 w = png_get_image_width(png, info), h = png_get_image_height(png, info);
  const int depth = png_get_bit_depth(png, info), type = png_get_color_type(png, info);
  if (w == 0 || h == 0 || w > 1u << 15 || h > 1u << 15) png_error(png, "image size out of range");
  if (depth == 16) png_set_strip_16(png);
  if (type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if ((type & PNG_COLOR_MASK_COLOR) == 0) {
    if (depth < 8) png_set_expand_gray_1_2_4_to_8(png);
    png_set_gray_to_rgb(png);
  }
  png_set_strip_alpha(png);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  if (png_get_rowbytes(png, info) != static_cast<png_size_t>(w) * 3)
    png_error(png, "unsupported pixel layout");
  out.width = static_cast<int>(w);
  out.height = static_cast<int>(h);
  out.rgb.assign(static_cast<std::size_t>(w) * h * 3, 0);
  rows.resize(h);
  for (png_uint_32 y = 0; y < h; ++y) rows[y] = out.pixel(0, static_cast<int>(y));
  png_read_image(png, rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

// JPEG with libjpeg's default decompression, as RGB.
struct JpegError {
  jpeg_error_mgr mgr;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX] = {};
};
extern "C" void jpegErrorExit(j_common_ptr cinfo) {
  auto* e = reinterpret_cast<JpegError*>(cinfo->err);
  (*cinfo->err->format_message)(cinfo, e->message);
  std::longjmp(e->jump, 1);
}
extern "C" void jpegSilent(j_common_ptr, int) {}

bool decodeJpeg(const std::string& bytes, RgbImage& out, std::string& error) {
  jpeg_decompress_struct cinfo{};
  JpegError err;
  cinfo.err = jpeg_std_error(&err.mgr);
  err.mgr.error_exit = jpegErrorExit;
  err.mgr.emit_message = jpegSilent;
  if (setjmp(err.jump)) {
    error = err.message;
    jpeg_destroy_decompress(&cinfo);
    return false;
  }
  jpeg_create_decompress(&cinfo);
  jpeg_mem_src(&cinfo, reinterpret_cast<const unsigned char*>(bytes.data()),
               static_cast<unsigned long>(bytes.size()));
  jpeg_read_header(&cinfo, TRUE);
  if (cinfo.jpeg_color_space == JCS_CMYK || cinfo.jpeg_color_space == JCS_YCCK) {
    std::snprintf(err.message, sizeof err.message, "CMYK JPEG is not supported");
    std::longjmp(err.jump, 1);
  }
  cinfo.out_color_space = JCS_RGB;
  jpeg_start_decompress(&cinfo);
  if (cinfo.output_components != 3 || cinfo.output_width > 1u << 15 ||
      cinfo.output_height > 1u << 15) {
    std::snprintf(err.message, sizeof err.message, "unsupported JPEG layout");
    std::longjmp(err.jump, 1);
  }
  out.width = static_cast<int>(cinfo.output_width);
  out.height = static_cast<int>(cinfo.output_height);
  out.rgb.assign(static_cast<std::size_t>(out.width) * out.height * 3, 0);
  while (cinfo.output_scanline < cinfo.output_height) {
    JSAMPROW row = out.pixel(0, static_cast<int>(cinfo.output_scanline));
    jpeg_read_scanlines(&cinfo, &row, 1);
  }
  jpeg_finish_decompress(&cinfo);
  jpeg_destroy_decompress(&cinfo);
  return true;
}
}  // namespace

RgbImage readImage(const std::filesystem::path& path) {
  const std::string bytes = readBinaryFile(path);
  checkSignature(path, bytes);
  const char* kind = signatureKind(bytes);
  RgbImage out;
  std::string error;
  bool ok = false;
  if (kind && std::string(kind) == "PNG") {
    PngSource src{bytes, 8, {}};
    ok = decodePng(src, out);
    error = src.error;
  } else if (kind) {
    ok = decodeJpeg(bytes, out, error);
  } else {
    error = "not a PNG or JPEG file";
  }
  if (!ok)
    throw FormatError("cannot decode image" + (error.empty() ? std::string() : ": " + error), path);
  return out;
}

void readImageSize(const std::filesystem::path& path, int& width, int& height) {
  // Decoding in full also proves the file is readable.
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
