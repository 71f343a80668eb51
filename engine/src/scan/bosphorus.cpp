#include "persona/scan/bosphorus.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <sstream>

#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/core/text.h"

namespace persona {

// ---------------------------------------------------------------- scan names

std::string ScanId::subjectName() const {
  char buf[16];
  std::snprintf(buf, sizeof buf, "bs%03d", subject);
  return buf;
}

std::string ScanId::stem() const {
  return subjectName() + "_" + std::string(categoryTag(category)) + "_" + code + "_" +
         std::to_string(replica);
}

std::string ScanId::className() const { return persona::className(category, code); }

bool ScanId::operator<(const ScanId& o) const {
  return std::tie(subject, category, code, replica) <
         std::tie(o.subject, o.category, o.code, o.replica);
}

ScanId ScanId::parse(const std::string& stem, const std::string& file) {
  const auto parts = text::split(stem, '_');
  const std::string& where = file.empty() ? stem : file;
  if (parts.size() < 4)
    throw FormatError("scan name '" + stem + "' is not bsNNN_CATEGORY_CODE_k", where);
  ScanId id;
  const std::string_view subj = parts.front();
  if (subj.size() < 3 || subj.substr(0, 2) != "bs" || !text::toLong(subj.substr(2)))
    throw FormatError("scan name '" + stem + "' does not start with bsNNN", where);
  id.subject = static_cast<int>(*text::toLong(subj.substr(2)));
  try {
    id.category = categoryFromTag(parts[1]);
  } catch (const InvalidArgument&) {
    throw FormatError(
        "scan name '" + stem + "' has unknown category '" + std::string(parts[1]) + "'", where);
  }
  const auto replica = text::toLong(parts.back());
  if (!replica || *replica < 0)
    throw FormatError("scan name '" + stem + "' does not end with a replica number", where);
  id.replica = static_cast<int>(*replica);
  for (std::size_t i = 2; i + 1 < parts.size(); ++i) {
    if (i > 2) id.code += "_";
    id.code += parts[i];
  }
  if (id.code.empty()) throw FormatError("scan name '" + stem + "' has an empty code", where);
  return id;
}

// ---------------------------------------------------------------- .bnt

std::size_t BntGrid::validCount() const {
  std::size_t n = 0;
  for (std::size_t i = 0; i < size(); ++i) n += isHole(i) ? 0 : 1;
  return n;
}

namespace {
template <typename T>
T take(const std::string& bytes, std::size_t& pos, const std::string& file, const char* field) {
  if (pos + sizeof(T) > bytes.size())
    throw FormatError(
        "truncated: file ends inside " + std::string(field) + " at byte " + std::to_string(pos),
        file, -1, field);
  T v;
  std::memcpy(&v, bytes.data() + pos, sizeof(T));
  pos += sizeof(T);
  return v;
}
template <typename T>
void put(std::string& out, T v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof(T));
}
constexpr const char* kPlaneNames[5] = {"X", "Y", "Z", "U", "V"};
}  // namespace

BntGrid parseBnt(const std::string& bytes, const std::string& file) {
  std::size_t pos = 0;
  BntGrid g;
  g.rows = take<std::uint16_t>(bytes, pos, file, "nrows");
  g.cols = take<std::uint16_t>(bytes, pos, file, "ncols");
  g.zmin = take<double>(bytes, pos, file, "zmin");
  if (!std::isfinite(g.zmin)) throw FormatError("zmin is not finite", file, -1, "zmin");
  const auto len = take<std::uint16_t>(bytes, pos, file, "image name length");
  if (pos + len > bytes.size())
    throw FormatError("truncated: file ends inside the image name", file, -1, "image name");
  g.imageName = bytes.substr(pos, len);
  pos += len;
  const auto n = take<std::uint32_t>(bytes, pos, file, "N");
  const std::uint64_t cells = static_cast<std::uint64_t>(g.rows) * g.cols;
  if (g.rows == 0 || g.cols == 0)
    throw FormatError("empty grid (" + std::to_string(g.rows) + "x" + std::to_string(g.cols) + ")",
                      file, -1, "nrows/ncols");
  if (n != cells * 5)
    throw FormatError("N = " + std::to_string(n) +
                          " but nrows*ncols*5 = " + std::to_string(cells * 5) + " (" +
                          std::to_string(g.rows) + "x" + std::to_string(g.cols) + ")",
                      file, -1, "N");
  const std::uint64_t need = pos + static_cast<std::uint64_t>(n) * 8;
  if (bytes.size() < need)
    throw FormatError("truncated: " + std::to_string(bytes.size()) + " bytes, the header says " +
                          std::to_string(need),
                      file);
  if (bytes.size() > need)
    throw FormatError("has " + std::to_string(bytes.size() - need) +
                          " bytes after the last plane (not a .bnt file?)",
                      file);
  std::vector<double>* planes[5] = {&g.x, &g.y, &g.z, &g.u, &g.v};
  const char* data = bytes.data() + pos;
  for (int p = 0; p < 5; ++p) {
    auto& plane = *planes[p];
    plane.resize(cells);
    for (int fileRow = 0; fileRow < g.rows; ++fileRow) {
      const int row = g.rows - 1 - fileRow;  // bottom-to-top on disk
      std::memcpy(plane.data() + static_cast<std::size_t>(row) * g.cols,
                  data + (static_cast<std::size_t>(p) * cells +
                          static_cast<std::size_t>(fileRow) * g.cols) *
                             8,
                  static_cast<std::size_t>(g.cols) * 8);
    }
    for (std::size_t i = 0; i < cells; ++i) {
      if (!std::isfinite(plane[i])) {
        const int row = static_cast<int>(i / g.cols), col = static_cast<int>(i % g.cols);
        throw FormatError(std::string(std::isnan(plane[i]) ? "NaN" : "infinite") + " " +
                              kPlaneNames[p] + " at row " + std::to_string(row) +
                              " (from top), col " + std::to_string(col),
                          file, -1, kPlaneNames[p]);
      }
    }
  }
  return g;
}

BntGrid readBnt(const std::filesystem::path& path) {
  return parseBnt(readBinaryFile(path), path.string());
}

std::filesystem::path bntImagePath(const std::filesystem::path& bnt, const BntGrid& grid) {
  return resolveInside(bnt.parent_path(), grid.imageName, bnt.string(), "image name");
}

std::string serializeBnt(const BntGrid& g) {
  const std::size_t cells = g.size();
  if (g.rows <= 0 || g.cols <= 0 || g.rows > 65535 || g.cols > 65535)
    throw InvalidArgument("grid size out of the .bnt range");
  for (const auto* plane : {&g.x, &g.y, &g.z, &g.u, &g.v})
    if (plane->size() != cells) throw InvalidArgument("grid plane size does not match rows*cols");
  if (g.imageName.size() > 65535) throw InvalidArgument("image name too long for .bnt");
  std::string out;
  out.reserve(18 + g.imageName.size() + cells * 40);
  put<std::uint16_t>(out, static_cast<std::uint16_t>(g.rows));
  put<std::uint16_t>(out, static_cast<std::uint16_t>(g.cols));
  put<double>(out, g.zmin);
  put<std::uint16_t>(out, static_cast<std::uint16_t>(g.imageName.size()));
  out += g.imageName;
  put<std::uint32_t>(out, static_cast<std::uint32_t>(cells * 5));
  for (const auto* plane : {&g.x, &g.y, &g.z, &g.u, &g.v})
    for (int fileRow = 0; fileRow < g.rows; ++fileRow) {
      const int row = g.rows - 1 - fileRow;
      out.append(
          reinterpret_cast<const char*>(plane->data() + static_cast<std::size_t>(row) * g.cols),
          static_cast<std::size_t>(g.cols) * 8);
    }
  return out;
}

void writeBnt(const std::filesystem::path& path, const BntGrid& grid) {
  writeFileAtomic(path, serializeBnt(grid));
}

// ---------------------------------------------------------------- .lm2 / .lm3

namespace {
struct Lines {
  std::vector<std::string> lines;
  std::size_t next = 0;
  std::string file;
  explicit Lines(const std::string& content, std::string f) : file(std::move(f)) {
    std::istringstream in(content);
    std::string l;
    while (std::getline(in, l)) {
      if (!l.empty() && l.back() == '\r') l.pop_back();
      lines.push_back(l);
    }
  }
  long lineNo() const { return static_cast<long>(next); }  // 1-based number of the last taken
  bool atEnd() const { return next >= lines.size(); }
  // Next line that is not blank.
  std::string_view nonBlank(const char* what) {
    while (next < lines.size() && text::trim(lines[next]).empty()) ++next;
    if (next >= lines.size())
      throw FormatError(std::string("truncated: expected ") + what, file, lineNo() + 1);
    return text::trim(lines[next++]);
  }
};

int parseCountLine(std::string_view line, Lines& in) {
  // "22 landmarks" or "22 landmarks:"
  const auto parts = text::splitBlanks(line);
  if (parts.size() != 2 || parts[1].rfind("landmarks", 0) != 0)
    throw FormatError("expected 'N landmarks', got '" + std::string(line) + "'", in.file,
                      in.lineNo());
  const auto n = text::toLong(parts[0]);
  if (!n || *n < 0 || *n > bosphorus::kCount)
    throw FormatError("landmark count must be 0.." + std::to_string(bosphorus::kCount), in.file,
                      in.lineNo(), "count");
  return static_cast<int>(*n);
}

int parseLabel(std::string_view line, Lines& in, std::vector<bool>& seen) {
  const int idx = bosphorus::indexOfLabel(line);
  if (idx < 0)
    throw FormatError("unknown landmark label '" + std::string(line) + "'", in.file, in.lineNo(),
                      "label");
  if (seen[idx])
    throw FormatError("landmark '" + std::string(line) + "' appears twice", in.file, in.lineNo(),
                      "label");
  seen[idx] = true;
  return idx;
}

template <int D>
Eigen::Matrix<double, D, 1> parseCoords(std::string_view line, Lines& in, std::string_view label) {
  const auto parts = text::splitBlanks(line);
  if (static_cast<int>(parts.size()) != D)
    throw FormatError(
        "expected " + std::to_string(D) + " coordinates, got '" + std::string(line) + "'", in.file,
        in.lineNo(), std::string(label));
  Eigen::Matrix<double, D, 1> p;
  for (int k = 0; k < D; ++k) {
    const auto v = text::toDouble(parts[k]);
    if (!v)
      throw FormatError("not a number: '" + std::string(parts[k]) + "'", in.file, in.lineNo(),
                        std::string(label));
    if (!std::isfinite(*v))
      throw FormatError("coordinate is not finite", in.file, in.lineNo(), std::string(label));
    p[k] = *v;
  }
  return p;
}

void expectHeader(Lines& in, std::string_view expected) {
  const auto line = in.nonBlank("the file header");
  if (line.rfind(expected, 0) != 0)
    throw FormatError("expected '" + std::string(expected) + "', got '" + std::string(line) + "'",
                      in.file, in.lineNo());
}
}  // namespace

Bosphorus2 parseLm2(const std::string& content, const std::string& file) {
  Lines in(content, file);
  expectHeader(in, "# 2D Landmark File");
  const int n = parseCountLine(in.nonBlank("'N landmarks'"), in);
  if (in.nonBlank("'Labels:'") != "Labels:")
    throw FormatError("expected 'Labels:'", file, in.lineNo());
  std::vector<bool> seen(bosphorus::kCount, false);
  std::vector<int> order;
  for (int i = 0; i < n; ++i) order.push_back(parseLabel(in.nonBlank("a label"), in, seen));
  const auto coordsHeader = in.nonBlank("'2D Image coordinates:'");
  if (coordsHeader.rfind("2D Image coordinates", 0) != 0)
    throw FormatError("expected '2D Image coordinates:', got '" + std::string(coordsHeader) + "'",
                      file, in.lineNo());
  Bosphorus2 out;
  for (int i = 0; i < n; ++i) {
    const int idx = order[i];
    out[idx] = parseCoords<2>(in.nonBlank("coordinates"), in, bosphorus::label(idx));
  }
  return out;
}

Lm3File parseLm3(const std::string& content, const std::string& file) {
  Lines in(content, file);
  expectHeader(in, "# 3D Landmark File");
  Lm3File out;
  // Optional info block: a line starting with '*', then text up to an empty line.
  if (!in.atEnd() && in.next < in.lines.size()) {
    std::size_t k = in.next;
    while (k < in.lines.size() && text::trim(in.lines[k]).empty()) ++k;
    if (k < in.lines.size() && text::trim(in.lines[k]).rfind("*", 0) == 0) {
      std::string info(text::trim(in.lines[k]).substr(1));
      ++k;
      while (k < in.lines.size() && !text::trim(in.lines[k]).empty()) {
        if (!info.empty()) info += "\n";
        info += in.lines[k++];
      }
      out.info = std::string(text::trim(info));
      in.next = k;
    }
  }
  const int n = parseCountLine(in.nonBlank("'N landmarks:'"), in);
  std::vector<bool> seen(bosphorus::kCount, false);
  for (int i = 0; i < n; ++i) {
    const int idx = parseLabel(in.nonBlank("a label"), in, seen);
    out.points[idx] = parseCoords<3>(in.nonBlank("coordinates"), in, bosphorus::label(idx));
  }
  return out;
}

Bosphorus2 readLm2(const std::filesystem::path& path) {
  return parseLm2(readTextFile(path, kMaxLandmarkFileBytes), path.string());
}
Lm3File readLm3(const std::filesystem::path& path) {
  return parseLm3(readTextFile(path, kMaxLandmarkFileBytes), path.string());
}

std::string formatLm2(const Bosphorus2& points) {
  int n = 0;
  for (const auto& p : points) n += p ? 1 : 0;
  std::string out = "# 2D Landmark File\n\n" + std::to_string(n) + " landmarks\n\nLabels:\n";
  for (int i = 0; i < bosphorus::kCount; ++i)
    if (points[i]) out += std::string(bosphorus::label(i)) + "\n";
  out += "\n2D Image coordinates:\n";
  for (const auto& p : points)
    if (p) out += text::formatDouble(p->x()) + " " + text::formatDouble(p->y()) + "\n";
  return out;
}

std::string formatLm3(const Lm3File& lm3) {
  int n = 0;
  for (const auto& p : lm3.points) n += p ? 1 : 0;
  std::string out = "# 3D Landmark File\n";
  if (!lm3.info.empty()) out += "*" + lm3.info + "\n";
  out += "\n" + std::to_string(n) + " landmarks:\n";
  for (int i = 0; i < bosphorus::kCount; ++i) {
    if (!lm3.points[i]) continue;
    const auto& p = *lm3.points[i];
    out += std::string(bosphorus::label(i)) + "\n" + text::formatDouble(p.x()) + " " +
           text::formatDouble(p.y()) + " " + text::formatDouble(p.z()) + "\n";
  }
  return out;
}

// ---------------------------------------------------------------- database folders

std::filesystem::path scanPathStem(const std::filesystem::path& dir, const ScanId& id) {
  return dir / id.subjectName() / id.stem();
}

ScanListing listScans(const std::filesystem::path& databaseDir,
                      const std::filesystem::path& landmarksDir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(databaseDir, ec))
    throw IoError("not a folder (or not readable)", databaseDir);
  std::map<std::string, ScanFiles> byStem;
  std::map<std::string, std::filesystem::path> unparsable, unreadableName;
  auto visit = [&](const std::filesystem::path& root, bool ptsOnly) {
    for (auto it = std::filesystem::recursive_directory_iterator(
             root, std::filesystem::directory_options::skip_permission_denied, ec);
         it != std::filesystem::recursive_directory_iterator(); it.increment(ec)) {
      if (ec) throw IoError("cannot list folder: " + ec.message(), root);
      if (!it->is_regular_file(ec)) continue;
      const auto& path = it->path();
      const std::string ext = path.extension().string();
      const std::string stem = path.stem().string();
      if (stem.rfind("bs", 0) != 0) continue;
      if (ptsOnly && ext != ".pts") continue;
      if (ext != ".bnt" && ext != ".lm2" && ext != ".lm3" && ext != ".png" && ext != ".pts")
        continue;
      if (!text::isValidUtf8(stem)) {  // scan names go into JSON files: reported, not run
        unreadableName.emplace(stem, path);
        continue;
      }
      auto found = byStem.find(stem);
      if (found == byStem.end()) {
        try {
          ScanFiles f;
          f.id = ScanId::parse(stem, path.string());
          found = byStem.emplace(stem, f).first;
        } catch (const FormatError& e) {
          unparsable.emplace(stem, path);
          continue;
        }
      }
      auto& f = found->second;
      if (ext == ".bnt")
        f.bnt = path;
      else if (ext == ".lm2")
        f.lm2 = path;
      else if (ext == ".lm3")
        f.lm3 = path;
      else if (ext == ".png")
        f.png = path;
      else if (ext == ".pts" && (ptsOnly || landmarksDir.empty()))
        f.pts = path;
    }
  };
  visit(databaseDir, false);
  if (!landmarksDir.empty()) {
    if (!std::filesystem::is_directory(landmarksDir, ec))
      throw IoError("landmark folder is not a folder", landmarksDir);
    visit(landmarksDir, true);
  }
  ScanListing out;
  for (auto& [stem, files] : byStem) {
    if (isExcluded(files.id.category)) {
      out.skipped.push_back(
          {stem, files.bnt,
           "excluded category: " + std::string(exclusionReason(files.id.category))});
      continue;
    }
    if (files.bnt.empty() && files.lm2.empty() && files.lm3.empty() && files.png.empty()) {
      // Only a landmark sidecar: not a scan of this database.
      out.skipped.push_back({stem, files.pts, "landmark file without scan files"});
      continue;
    }
    out.scans.push_back(std::move(files));
  }
  for (const auto& [stem, path] : unparsable)
    out.skipped.push_back({stem, path, "file name does not follow bsNNN_CATEGORY_CODE_k"});
  for (const auto& [stem, path] : unreadableName)
    out.skipped.push_back({stem, path, "file name is not valid UTF-8"});
  std::sort(out.scans.begin(), out.scans.end(),
            [](const ScanFiles& a, const ScanFiles& b) { return a.id < b.id; });
  return out;
}

}  // namespace persona
