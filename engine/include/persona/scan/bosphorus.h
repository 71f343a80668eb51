#pragma once
// The Bosphorus 3D face database formats (docs/formats.md): scan names, .bnt depth
// grids, .lm2/.lm3 landmark files, and a database folder scan.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "persona/core/classes.h"
#include "persona/core/landmarks.h"

namespace persona {

// bsNNN_<CATEGORY>_<CODE>_<k>
struct ScanId {
  int subject = 0;
  Category category = Category::Neutral;
  std::string code;  // "N", "HAPPY", "12L", "R10", "EYE", "A22A25"
  int replica = 0;

  std::string stem() const;         // "bs001_LFAU_12L_0"
  std::string className() const;    // "LFAU_12L"; "N" for neutrals
  std::string subjectName() const;  // "bs001"
  // Throws FormatError naming 'file' when the stem does not follow the convention.
  static ScanId parse(const std::string& stem, const std::string& file = {});
  bool operator<(const ScanId& o) const;
  bool operator==(const ScanId& o) const = default;
};

// A .bnt grid. In memory row 0 is the TOP row of the face (the file stores rows
// bottom-to-top; the reader and writer flip). Index = row * cols + col.
struct BntGrid {
  int rows = 0;
  int cols = 0;
  double zmin = -1e9;  // background marker in x, y and z
  std::string imageName;
  std::vector<double> x, y, z, u, v;

  std::size_t size() const { return static_cast<std::size_t>(rows) * cols; }
  std::size_t index(int row, int col) const { return static_cast<std::size_t>(row) * cols + col; }
  bool isHole(std::size_t i) const { return z[i] == zmin; }
  std::size_t validCount() const;
};

// Throws IoError/FormatError naming the file: truncated data, N != rows*cols*5, NaN or
// infinite coordinates, impossible sizes.
BntGrid readBnt(const std::filesystem::path& path);
BntGrid parseBnt(const std::string& bytes, const std::string& fileNameForErrors);
// The photo the header of `bnt` names, resolved inside the .bnt's folder; FormatError naming
// the .bnt and its "image name" when the name is absolute or leads out of that folder.
std::filesystem::path bntImagePath(const std::filesystem::path& bnt, const BntGrid& grid);
std::string serializeBnt(const BntGrid& grid);
void writeBnt(const std::filesystem::path& path, const BntGrid& grid);

struct Lm3File {
  Bosphorus3 points;
  std::string info;  // the text after a '*' on line 2, if any
};
Bosphorus2 readLm2(const std::filesystem::path& path);
Bosphorus2 parseLm2(const std::string& text, const std::string& file);
std::string formatLm2(const Bosphorus2& points);
Lm3File readLm3(const std::filesystem::path& path);
Lm3File parseLm3(const std::string& text, const std::string& file);
std::string formatLm3(const Lm3File& lm3);

// One scan's files. A path is empty when that file does not exist.
struct ScanFiles {
  ScanId id;
  std::filesystem::path bnt, lm2, lm3, png, pts;
};

struct SkippedScan {
  std::string stem;
  std::filesystem::path file;
  std::string reason;
};

struct ScanListing {
  std::vector<ScanFiles> scans;      // usable categories, sorted by id
  std::vector<SkippedScan> skipped;  // excluded categories and unparsable names
};

// Finds scans below a database folder (the real layout has one folder per subject; any
// depth is accepted). A scan is known by any of its files; .pts sidecars with the same stem
// are picked up from the same folder or from landmarksDir when given.
ScanListing listScans(const std::filesystem::path& databaseDir,
                      const std::filesystem::path& landmarksDir = {});

// Standard location of a scan's files inside a database folder, as the generator writes it.
std::filesystem::path scanPathStem(const std::filesystem::path& databaseDir, const ScanId& id);

}  // namespace persona
