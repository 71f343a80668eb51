// clang-format off
#include <cstdio>  // jpeglib.h uses FILE and size_t without including them
#include <jpeglib.h>
// clang-format on
#include <png.h>

#include <QTemporaryDir>
#include <QtTest>
#include <array>
#include <cstdio>
#include <cstdlib>

#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/core/image.h"
#include "persona/core/landmark_correspondence.h"
#include "persona/core/landmarks.h"
#include "persona/core/pts.h"

namespace {
// A PNG of the given libpng colour type and bit depth, written with libpng itself: rows of
// 'bytes' per row. Palette images get a 3-entry palette (red, green, blue).
void writeRawPng(const std::filesystem::path& path, int w, int h, int type, int depth,
                 const std::vector<std::vector<png_byte>>& rows) {
  FILE* f = std::fopen(path.c_str(), "wb");
  QVERIFY(f);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  png_init_io(png, f);
  png_set_IHDR(png, info, w, h, depth, type, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_color palette[3] = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}};
  if (type == PNG_COLOR_TYPE_PALETTE) png_set_PLTE(png, info, palette, 3);
  png_write_info(png, info);
  for (const auto& r : rows) png_write_row(png, r.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  std::fclose(f);
}
}  // namespace

class TestCore : public QObject {
  Q_OBJECT
 private slots:
  void mirrorIsAnInvolution() {
    for (int i = 0; i < persona::ibug::kCount; ++i)
      QCOMPARE(persona::ibug::mirror(persona::ibug::mirror(i)), i);
    QCOMPARE(persona::ibug::mirror(36), 45);
  }

  // readImage decodes with libpng and libjpeg (no OpenCV imgcodecs): RGB round trip through
  // writePng, palette and 16-bit grey expanded to 8-bit RGB as OpenCV's IMREAD_COLOR did,
  // JPEG as RGB, a truncated file refused naming the file.
  void imagesDecode() {
    QTemporaryDir tmp;
    const std::filesystem::path dir = tmp.path().toStdString();
    persona::RgbImage rgb;
    rgb.width = 7;
    rgb.height = 5;
    for (int k = 0; k < 7 * 5 * 3; ++k) rgb.rgb.push_back(static_cast<std::uint8_t>(k * 7));
    persona::writePng(dir / "rgb.png", rgb);
    const persona::RgbImage back = persona::readImage(dir / "rgb.png");
    QCOMPARE(back.width, 7);
    QCOMPARE(back.height, 5);
    QVERIFY(back.rgb == rgb.rgb);

    writeRawPng(dir / "palette.png", 3, 1, PNG_COLOR_TYPE_PALETTE, 8, {{2, 0, 1}});
    const persona::RgbImage pal = persona::readImage(dir / "palette.png");
    QVERIFY((pal.rgb == std::vector<std::uint8_t>{0, 0, 255, 255, 0, 0, 0, 255, 0}));

    // 16-bit grey 0x1234 and 0xff00: high bytes 0x12 and 0xff in every channel.
    writeRawPng(dir / "grey16.png", 2, 1, PNG_COLOR_TYPE_GRAY, 16, {{0x12, 0x34, 0xff, 0x00}});
    const persona::RgbImage grey = persona::readImage(dir / "grey16.png");
    QVERIFY((grey.rgb == std::vector<std::uint8_t>{0x12, 0x12, 0x12, 0xff, 0xff, 0xff}));

    // A flat colour survives JPEG within a few levels.
    {
      jpeg_compress_struct c{};
      jpeg_error_mgr err{};
      c.err = jpeg_std_error(&err);
      jpeg_create_compress(&c);
      FILE* f = std::fopen((dir / "flat.jpg").c_str(), "wb");
      jpeg_stdio_dest(&c, f);
      c.image_width = 16;
      c.image_height = 8;
      c.input_components = 3;
      c.in_color_space = JCS_RGB;
      jpeg_set_defaults(&c);
      jpeg_set_quality(&c, 95, TRUE);
      jpeg_start_compress(&c, TRUE);
      std::vector<JSAMPLE> row(16 * 3);
      for (int x = 0; x < 16; ++x) {
        row[3 * x] = 200;
        row[3 * x + 1] = 100;
        row[3 * x + 2] = 50;
      }
      while (c.next_scanline < c.image_height) {
        JSAMPROW r = row.data();
        jpeg_write_scanlines(&c, &r, 1);
      }
      jpeg_finish_compress(&c);
      jpeg_destroy_compress(&c);
      std::fclose(f);
    }
    const persona::RgbImage jpg = persona::readImage(dir / "flat.jpg");
    QCOMPARE(jpg.width, 16);
    QCOMPARE(jpg.height, 8);
    for (std::size_t k = 0; k < jpg.rgb.size(); ++k)
      QVERIFY(std::abs(int(jpg.rgb[k]) - int(std::array<int, 3>{200, 100, 50}[k % 3])) <= 4);

    // Truncated: a FormatError naming the file.
    const std::string bytes = persona::readBinaryFile(dir / "rgb.png");
    persona::writeFileAtomic(dir / "cut.png", bytes.substr(0, bytes.size() / 2));
    try {
      persona::readImage(dir / "cut.png");
      QFAIL("a truncated PNG was decoded");
    } catch (const persona::FormatError& e) {
      QVERIFY2(std::string(e.what()).find("cut.png") != std::string::npos, e.what());
    }
  }

  void bosphorusCounterpartsMirrorLikeTheirLabels() {
    namespace b = persona::bosphorus;
    QCOMPARE(b::ibugCounterpart(b::NoseTip), persona::ibug::kNoseTip);
    QCOMPARE(b::ibugCounterpart(b::ChinMiddle), 8);
    QCOMPARE(b::ibugCounterpart(b::NoseSaddleLeft), -1);
    // Swapping "left" and "right" in a label gives the mirror-image iBUG point.
    int pairs = 0;
    for (int i = 0; i < b::kCount; ++i) {
      std::string mirrored(b::label(i));
      for (char& c : mirrored) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      using Swap = std::pair<const char*, const char*>;
      for (auto [from, to] : {Swap{"left", "#"}, Swap{"right", "left"}, Swap{"#", "right"}})
        if (auto at = mirrored.find(from); at != std::string::npos)
          mirrored.replace(at, std::string_view(from).size(), to);
      const int j = b::indexOfLabel(mirrored);
      QVERIFY2(j >= 0, mirrored.c_str());
      if (b::ibugCounterpart(i) < 0) {
        QCOMPARE(b::ibugCounterpart(j), -1);
        continue;
      }
      QCOMPARE(persona::ibug::mirror(b::ibugCounterpart(i)), b::ibugCounterpart(j));
      pairs += i != j ? 1 : 0;
    }
    QCOMPARE(pairs, 14);  // 7 left/right pairs with a counterpart
    QVERIFY_EXCEPTION_THROWN(b::ibugCounterpart(22), persona::InvalidArgument);
  }
};

QTEST_APPLESS_MAIN(TestCore)
#include "test_core.moc"
