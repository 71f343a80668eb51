#include "persona/core/image.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "persona/core/error.h"
#include "persona/core/files.h"

namespace persona {

RgbImage readImage(const std::filesystem::path& path) {
  const std::string bytes = readBinaryFile(path);
  cv::Mat bgr;
  try {
    bgr = cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8UC1,
                               const_cast<char*>(bytes.data())),
                       cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    throw FormatError(std::string("cannot decode image: ") + e.what(), path);
  }
  if (bgr.empty()) throw FormatError("cannot decode image (corrupt or not PNG/JPEG)", path);
  RgbImage out;
  out.width = bgr.cols;
  out.height = bgr.rows;
  out.rgb.resize(static_cast<std::size_t>(out.width) * out.height * 3);
  cv::Mat rgb(bgr.rows, bgr.cols, CV_8UC3, out.rgb.data());
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return out;
}

void readImageSize(const std::filesystem::path& path, int& width, int& height) {
  // OpenCV has no header-only query; decoding also proves the file is readable.
  const RgbImage img = readImage(path);
  width = img.width;
  height = img.height;
}

void writePng(const std::filesystem::path& path, const RgbImage& image, int compression) {
  if (image.empty() || image.rgb.size() != static_cast<std::size_t>(image.width) * image.height * 3)
    throw InvalidArgument("image buffer does not match its size", path);
  cv::Mat rgb(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  std::vector<unsigned char> buf;
  // Run-length strategy: as small as the default on rendered and photographic faces and
  // faster to encode (measured: 8.5 vs 13 ms for a 480x600 photo at level 1).
  if (!cv::imencode(".png", bgr, buf,
                    {cv::IMWRITE_PNG_COMPRESSION, compression, cv::IMWRITE_PNG_STRATEGY,
                     cv::IMWRITE_PNG_STRATEGY_RLE}))
    throw IoError("PNG encoding failed", path);
  writeFileAtomic(path, std::string_view(reinterpret_cast<const char*>(buf.data()), buf.size()));
}

}  // namespace persona
