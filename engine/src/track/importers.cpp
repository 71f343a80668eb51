#include "persona/track/importers.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/json_fields.h"
#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/core/pts.h"
#include "persona/core/text.h"

namespace persona {

using nlohmann::json;

ImportKind importKindFromName(const std::string& name) {
  if (name == "openface") return ImportKind::OpenFace;
  if (name == "mediapipe") return ImportKind::MediaPipe;
  if (name == "pts") return ImportKind::Pts;
  if (name == "faceapi") return ImportKind::FaceApi;
  throw InvalidArgument("unknown import format '" + name +
                        "' (expected openface, mediapipe, pts or faceapi)");
}

std::string_view importKindName(ImportKind kind) {
  switch (kind) {
    case ImportKind::OpenFace:
      return "openface";
    case ImportKind::MediaPipe:
      return "mediapipe";
    case ImportKind::Pts:
      return "pts";
    case ImportKind::FaceApi:
      return "faceapi";
  }
  return "";
}

namespace {

// Median spacing of successive times -> frame rate; fallback when there is none.
double fpsFromTimes(const std::vector<double>& times, double fallback) {
  std::vector<double> d;
  for (std::size_t i = 1; i < times.size(); ++i)
    if (times[i] > times[i - 1]) d.push_back(times[i] - times[i - 1]);
  if (d.empty()) return fallback;
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return 1.0 / d[d.size() / 2];
}

void finishTrack(Track& t, const ImportOptions& o) {
  int last = -1;
  std::vector<double> times;
  for (auto& face : t.faces) {
    std::sort(face.frames.begin(), face.frames.end(),
              [](const TrackFrame& a, const TrackFrame& b) { return a.index < b.index; });
    if (!face.frames.empty()) last = std::max(last, face.frames.back().index);
    if (times.empty())
      for (const auto& f : face.frames) times.push_back(f.time);
  }
  if (t.video.fps <= 0) t.video.fps = o.fps > 0 ? o.fps : fpsFromTimes(times, 30.0);
  if (t.video.frameCount <= 0) t.video.frameCount = last + 1;
  if (t.video.width <= 0) t.video.width = o.width;
  if (t.video.height <= 0) t.video.height = o.height;
  for (std::size_t k = 0; k < t.faces.size(); ++k)
    if (t.faces[k].label.empty()) t.faces[k].label = "face " + std::to_string(t.faces[k].id);
}

FaceTrack& faceWithId(Track& t, int id) {
  for (auto& f : t.faces)
    if (f.id == id) return f;
  FaceTrack f;
  f.id = id;
  t.faces.push_back(std::move(f));
  return t.faces.back();
}

double clamp01(double v) { return std::clamp(v, 0.0, 1.0); }

// Frame indices and face ids read from files: whole numbers that fit an int with room for
// "one past the last" (frame_count = last + 1, next id = id + 1).
constexpr int kMaxIndex = INT_MAX - 1;

// ---------------------------------------------------------------- OpenFace CSV
struct Csv {
  const std::string& file;
  std::vector<std::string> header;
  std::map<std::string, int> column;

  int require(const std::string& name) const {
    auto it = column.find(name);
    if (it == column.end())
      throw FormatError("missing from the header", file, 1, "column '" + name + "'");
    return it->second;
  }
  int optional(const std::string& name) const {
    auto it = column.find(name);
    return it == column.end() ? -1 : it->second;
  }
  double number(const std::vector<std::string_view>& row, int col, long line) const {
    const auto v = text::toDouble(row[col]);
    if (!v || !std::isfinite(*v))
      throw FormatError("not a number: '" + std::string(row[col]) + "'", file, line,
                        "column " + std::to_string(col + 1) + " '" + header[col] + "'");
    return *v;
  }
  // A whole number in [lo, kMaxIndex] (frame, face_id): 3e9 or 2.5 is an error, not a wrap.
  int whole(const std::vector<std::string_view>& row, int col, long line, int lo) const {
    const auto v = detail::wholeInt(number(row, col, line), lo, kMaxIndex);
    if (!v)
      throw FormatError("expected " + detail::wholeRange(lo, kMaxIndex) + ", found '" +
                            std::string(row[col]) + "'",
                        file, line, "column " + std::to_string(col + 1) + " '" + header[col] + "'");
    return *v;
  }
};

}  // namespace

Track parseOpenFace(const std::string& content, const std::string& file, const ImportOptions& o) {
  // A UTF-8 byte-order mark (spreadsheet exports write one) is not part of the first column name.
  constexpr std::string_view kBom = "\xEF\xBB\xBF";
  std::istringstream in(content.rfind(kBom, 0) == 0 ? content.substr(kBom.size()) : content);
  std::string raw;
  long lineNo = 0;
  Csv csv{file, {}, {}};
  // Header.
  while (std::getline(in, raw)) {
    ++lineNo;
    if (!text::trim(raw).empty()) break;
  }
  if (lineNo == 0 || text::trim(raw).empty()) throw FormatError("empty file (no header)", file);
  for (auto f : text::split(raw, ',')) csv.header.emplace_back(f);
  for (std::size_t i = 0; i < csv.header.size(); ++i) {
    if (csv.column.count(csv.header[i]))
      throw FormatError("column '" + csv.header[i] + "' appears twice", file, lineNo,
                        "column " + std::to_string(i + 1));
    csv.column[csv.header[i]] = static_cast<int>(i);
  }
  // Landmark columns: exactly x_0..x_67 and y_0..y_67.
  int xCount = 0;
  while (csv.column.count("x_" + std::to_string(xCount))) ++xCount;
  if (xCount != ibug::kCount && xCount > 0)
    throw FormatError("has " + std::to_string(xCount) + " 2D landmark columns x_0..x_" +
                          std::to_string(xCount - 1) + ", expected 68",
                      file, lineNo, "column 'x_" + std::to_string(xCount) + "'");
  const int cFrame = csv.require("frame");
  const int cTime = csv.require("timestamp");
  const int cConf = csv.require("confidence");
  const int cSuccess = csv.require("success");
  const int cFace = csv.optional("face_id");
  std::vector<int> cx(ibug::kCount), cy(ibug::kCount);
  for (int i = 0; i < ibug::kCount; ++i) {
    cx[i] = csv.require("x_" + std::to_string(i));
    cy[i] = csv.require("y_" + std::to_string(i));
  }
  const char* poseNames[6] = {"pose_Rx", "pose_Ry", "pose_Rz", "pose_Tx", "pose_Ty", "pose_Tz"};
  std::vector<int> cPose;
  for (const char* n : poseNames)
    if (int c = csv.optional(n); c >= 0) cPose.push_back(c);
  const bool hasPose = cPose.size() == 6;

  Track t;
  t.tracker = "openface";
  long rows = 0;
  while (std::getline(in, raw)) {
    ++lineNo;
    if (text::trim(raw).empty()) continue;
    const auto row = text::split(raw, ',');
    if (row.size() != csv.header.size())
      throw FormatError("has " + std::to_string(row.size()) + " columns, the header has " +
                            std::to_string(csv.header.size()),
                        file, lineNo,
                        "column " + std::to_string(std::min(row.size(), csv.header.size()) + 1));
    TrackFrame f;
    f.index = csv.whole(row, cFrame, lineNo, 1) - 1;  // 1-based in the file
    f.time = csv.number(row, cTime, lineNo);
    f.confidence = clamp01(csv.number(row, cConf, lineNo));
    f.success = csv.number(row, cSuccess, lineNo) != 0.0;
    f.source = FrameSource::Imported;
    const int faceId = cFace >= 0 ? csv.whole(row, cFace, lineNo, 0) : 0;
    if (f.success) {
      for (int i = 0; i < ibug::kCount; ++i)
        f.points.emplace_back(csv.number(row, cx[i], lineNo), csv.number(row, cy[i], lineNo));
      if (hasPose) {
        HeadPose p;
        Eigen::Vector3d tr;
        for (int k = 0; k < 3; ++k) {
          p.rotation[k] = csv.number(row, cPose[k], lineNo);
          tr[k] = csv.number(row, cPose[3 + k], lineNo);
        }
        p.translation = tr;
        p.source = "openface";
        f.pose = p;
      }
    }
    FaceTrack& face = faceWithId(t, faceId);
    if (!face.frames.empty() && face.frames.back().index >= f.index)
      throw FormatError("frame " + std::to_string(f.index + 1) + " of face " +
                            std::to_string(faceId) + " is not after the previous one",
                        file, lineNo, "column " + std::to_string(cFrame + 1) + " 'frame'");
    face.frames.push_back(std::move(f));
    ++rows;
  }
  if (rows == 0) throw FormatError("has a header but no data rows", file, lineNo);
  finishTrack(t, o);
  validateTrack(t, file);
  return t;
}

Track importOpenFace(const std::filesystem::path& csv, const ImportOptions& o) {
  return parseOpenFace(readTextFile(csv), csv.string(), o);
}

// ---------------------------------------------------------------- MediaPipe JSON
const std::vector<int>& mediapipeToIbug() {
  static const std::vector<int> map = {
      // jaw 0-16, subject's right (image left) to left, chin = 152
      127, 234, 93, 132, 58, 172, 136, 150, 152, 379, 365, 397, 288, 361, 323, 454, 356,
      // right brow 17-21 (outer to inner), left brow 22-26 (inner to outer)
      70, 63, 105, 66, 107, 336, 296, 334, 293, 300,
      // nose bridge 27-30, lower nose 31-35
      168, 197, 5, 4, 98, 97, 2, 326, 327,
      // right eye 36-41 (outer 33, inner 133), left eye 42-47 (inner 362, outer 263)
      33, 160, 158, 133, 153, 144, 362, 385, 387, 263, 373, 380,
      // outer lips 48-59 (corners 61, 291; upper middle 0; lower middle 17)
      61, 39, 37, 0, 267, 269, 291, 405, 314, 17, 84, 181,
      // inner lips 60-67 (corners 78, 308; upper 13; lower 14)
      78, 82, 13, 312, 308, 317, 14, 87};
  return map;
}

Points2 ibugFromMediaPipe(const Points2& mesh) {
  if (mesh.size() != 478 && mesh.size() != 468)
    throw InvalidArgument("a MediaPipe face mesh has 478 (or 468) points, not " +
                          std::to_string(mesh.size()));
  Points2 out;
  out.reserve(ibug::kCount);
  for (int m : mediapipeToIbug()) out.push_back(mesh[static_cast<std::size_t>(m)]);
  return out;
}

namespace {
struct JsonReader : detail::JsonFields {
  // {"x":..,"y":..} or {"_x":..,"_y":..} or [x, y, ...].
  Point2 point(const json& j, const std::string& field) const {
    if (j.is_array()) {
      if (j.size() < 2) fail(field, "expected [x, y]");
      return {number(j[0], field + "[0]"), number(j[1], field + "[1]")};
    }
    if (j.is_object()) {
      const char* kx = j.contains("x") ? "x" : "_x";
      const char* ky = j.contains("y") ? "y" : "_y";
      if (!j.contains(kx) || !j.contains(ky)) fail(field, "expected x and y");
      return {number(j[kx], field + "." + kx), number(j[ky], field + "." + ky)};
    }
    fail(field, "expected a point");
  }
};

}  // namespace

namespace {
Track parseMediaPipeBody(const std::string& text, const std::string& file, const ImportOptions& o) {
  const json j = detail::parseJson(text, file);
  const JsonReader rd{{file}};
  if (!j.is_object() || !j.contains("frames") || !j["frames"].is_array())
    rd.fail("frames", "expected an object with a 'frames' list");
  Track t;
  t.tracker = "mediapipe";
  // The caller's size (--size, --video) wins over the file's: it is the real image size.
  int width = o.width, height = o.height;
  if (width <= 0 && j.contains("width")) width = rd.wholeNumber(j["width"], "width", 0);
  if (height <= 0 && j.contains("height")) height = rd.wholeNumber(j["height"], "height", 0);
  if (width <= 0 || height <= 0)
    rd.fail("width",
            "MediaPipe coordinates are normalised: the file (or the import options) "
            "must give 'width' and 'height'");
  t.video.width = width;
  t.video.height = height;
  const double fps = j.contains("fps") ? rd.number(j["fps"], "fps") : o.fps;
  t.video.fps = fps;
  t.meshScheme = kMediaPipeMeshScheme;  // the 478 (or 468) points are kept as each frame's mesh
  const json& frames = j["frames"];
  int nFaces = 0;
  std::vector<std::pair<int, double>> indexTime;  // per entry of "frames", read once
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const std::string p = "frames[" + std::to_string(i) + "]";
    const json& jf = frames[i];
    if (!jf.is_object()) rd.fail(p, "expected an object");
    if (!jf.contains("frame") && i > static_cast<std::size_t>(kMaxIndex))
      rd.fail(p, "too many frames");
    const int index = jf.contains("frame") ? rd.wholeNumber(jf["frame"], p + ".frame", 0, kMaxIndex)
                                           : static_cast<int>(i);
    double time = index / (fps > 0 ? fps : 30.0);
    if (jf.contains("timestamp_ms"))
      time = rd.number(jf["timestamp_ms"], p + ".timestamp_ms") / 1000.0;
    indexTime.emplace_back(index, time);
    if (!jf.contains("face_landmarks") || !jf["face_landmarks"].is_array())
      rd.fail(p + ".face_landmarks", "missing (a list of faces, each a list of landmarks)");
    const json& facesJ = jf["face_landmarks"];
    nFaces = std::max(nFaces, static_cast<int>(facesJ.size()));
    for (std::size_t k = 0; k < facesJ.size(); ++k) {
      const std::string fp = p + ".face_landmarks[" + std::to_string(k) + "]";
      const json& lm = facesJ[k];
      if (!lm.is_array() || (lm.size() != 478 && lm.size() != 468))
        rd.fail(fp, "expected 478 (or 468) landmarks, found " +
                        std::to_string(lm.is_array() ? lm.size() : 0));
      TrackFrame f;
      f.index = index;
      f.time = time;
      f.success = true;
      f.confidence = 1.0;
      f.source = FrameSource::Imported;
      for (std::size_t m = 0; m < lm.size(); ++m) {
        const Point2 q = rd.point(lm[m], fp + "[" + std::to_string(m) + "]");
        f.mesh.emplace_back(q.x() * width, q.y() * height);
      }
      f.points = ibugFromMediaPipe(f.mesh);
      faceWithId(t, static_cast<int>(k)).frames.push_back(std::move(f));
    }
  }
  // Frames where a face is absent are recorded as failures so that rates are right.
  for (const auto& [frameIndex, time] : indexTime) {
    const int index = frameIndex;  // clang 14 cannot capture a structured binding
    for (int k = 0; k < nFaces; ++k) {
      FaceTrack& face = faceWithId(t, k);
      if (std::none_of(face.frames.begin(), face.frames.end(),
                       [&](const TrackFrame& f) { return f.index == index; })) {
        TrackFrame f;
        f.index = index;
        f.time = time;
        face.frames.push_back(f);
      }
    }
  }
  finishTrack(t, o);
  validateTrack(t, file);
  return t;
}

}  // namespace

Track parseMediaPipe(const std::string& text, const std::string& file, const ImportOptions& o) {
  return detail::guardJson(file, [&] { return parseMediaPipeBody(text, file, o); });
}

Track importMediaPipe(const std::filesystem::path& path, const ImportOptions& o) {
  return parseMediaPipe(readTextFile(path), path.string(), o);
}

// ---------------------------------------------------------------- .pts sequences
namespace {
// Natural order: digit runs compare as numbers ("f2" < "f10").
bool naturalLess(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) &&
        std::isdigit(static_cast<unsigned char>(b[j]))) {
      std::size_t i2 = i, j2 = j;
      while (i2 < a.size() && std::isdigit(static_cast<unsigned char>(a[i2]))) ++i2;
      while (j2 < b.size() && std::isdigit(static_cast<unsigned char>(b[j2]))) ++j2;
      const std::string na = a.substr(i, i2 - i), nb = b.substr(j, j2 - j);
      const auto sa = na.find_first_not_of('0'), sb = nb.find_first_not_of('0');
      const std::string ta = sa == std::string::npos ? "" : na.substr(sa);
      const std::string tb = sb == std::string::npos ? "" : nb.substr(sb);
      if (ta.size() != tb.size()) return ta.size() < tb.size();
      if (ta != tb) return ta < tb;
      i = i2;
      j = j2;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j;
}
}  // namespace

std::vector<std::filesystem::path> listPtsSequence(const std::filesystem::path& p) {
  std::error_code ec;
  std::vector<std::filesystem::path> out;
  if (std::filesystem::is_directory(p, ec)) {
    for (const auto& e : std::filesystem::directory_iterator(p, ec))
      if (e.is_regular_file() && e.path().extension() == ".pts") out.push_back(e.path());
    if (ec) throw IoError("cannot list folder: " + ec.message(), p);
    std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
      return naturalLess(a.filename().string(), b.filename().string());
    });
    if (out.empty()) throw FormatError("folder holds no .pts files", p);
    return out;
  }
  if (p.extension() == ".pts") return {p};
  const std::string list = readTextFile(p, kMaxLandmarkFileBytes);
  std::istringstream in(list);
  std::string raw;
  long lineNo = 0;
  while (std::getline(in, raw)) {
    ++lineNo;
    const auto line = text::trim(raw);
    if (line.empty() || line.front() == '#') continue;
    try {
      // Names inside the list's folder only: a list must not make the importer read
      // /etc/passwd or /dev/zero.
      out.push_back(resolveInside(p.parent_path(), std::string(line), p.string(), {}));
    } catch (const FormatError& e) {
      throw FormatError(e.message(), p.string(), lineNo);
    }
  }
  if (out.empty()) throw FormatError("list names no .pts files", p);
  return out;
}

Track importPtsSequence(const std::vector<std::filesystem::path>& files, const ImportOptions& o) {
  Track t;
  t.tracker = "pts";
  const double fps = o.fps > 0 ? o.fps : 30.0;
  t.video.fps = fps;
  FaceTrack face;
  face.id = 0;
  for (std::size_t i = 0; i < files.size(); ++i) {
    TrackFrame f;
    f.index = static_cast<int>(i);
    f.time = i / fps;
    f.points = readPts(files[i], ibug::kCount);
    f.success = true;
    f.confidence = 1.0;
    f.source = FrameSource::Imported;
    face.frames.push_back(std::move(f));
  }
  t.faces.push_back(std::move(face));
  finishTrack(t, o);
  validateTrack(t, files.empty() ? std::string() : files.front().string());
  return t;
}

// ---------------------------------------------------------------- face-api JSON
namespace {
Track parseFaceApiBody(const std::string& text, const std::string& file, const ImportOptions& o) {
  const json j = detail::parseJson(text, file);
  const JsonReader rd{{file}};
  const json* framesP = &j;
  Track t;
  t.tracker = "faceapi";
  double fps = o.fps;
  if (j.is_object()) {
    if (!j.contains("frames")) rd.fail("frames", "missing");
    framesP = &j["frames"];
    if (j.contains("fps")) fps = rd.number(j["fps"], "fps");
    if (j.contains("width")) t.video.width = rd.wholeNumber(j["width"], "width", 0);
    if (j.contains("height")) t.video.height = rd.wholeNumber(j["height"], "height", 0);
  }
  const json& frames = *framesP;
  if (!frames.is_array()) rd.fail("frames", "not a list");
  t.video.fps = fps;
  const double step = 1.0 / (fps > 0 ? fps : 30.0);
  // Faces without an "id" are matched to the previous frame's faces by box overlap.
  std::map<int, Box> lastBox;
  int nextId = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const std::string p = "frames[" + std::to_string(i) + "]";
    const json& jf = frames[i];
    const json* results = &jf;
    if (i > static_cast<std::size_t>(kMaxIndex)) rd.fail(p, "too many frames");
    int index = static_cast<int>(i);
    double time = index * step;
    if (jf.is_object()) {
      if (jf.contains("frame")) index = rd.wholeNumber(jf["frame"], p + ".frame", 0, kMaxIndex);
      time = index * step;
      if (jf.contains("time")) time = rd.number(jf["time"], p + ".time");
      if (!jf.contains("faces")) rd.fail(p + ".faces", "missing");
      results = &jf["faces"];
    }
    if (!results->is_array()) rd.fail(p + ".faces", "not a list");
    std::vector<int> usedIds;
    for (std::size_t k = 0; k < results->size(); ++k) {
      const std::string fp = p + ".faces[" + std::to_string(k) + "]";
      const json& r = (*results)[k];
      if (!r.is_object() || !r.contains("landmarks")) rd.fail(fp + ".landmarks", "missing");
      const json& lm = r["landmarks"];
      const json* positions = nullptr;
      if (lm.is_array())
        positions = &lm;
      else if (lm.is_object() && lm.contains("_positions"))
        positions = &lm["_positions"];
      else if (lm.is_object() && lm.contains("positions"))
        positions = &lm["positions"];
      if (!positions || !positions->is_array())
        rd.fail(fp + ".landmarks", "expected a list of positions");
      if (positions->size() != static_cast<std::size_t>(ibug::kCount))
        rd.fail(fp + ".landmarks",
                "expected 68 points, found " + std::to_string(positions->size()));
      TrackFrame f;
      f.index = index;
      f.time = time;
      f.success = true;
      f.confidence = 1.0;
      f.source = FrameSource::Imported;
      for (std::size_t m = 0; m < positions->size(); ++m)
        f.points.push_back(rd.point((*positions)[m], fp + ".landmarks[" + std::to_string(m) + "]"));
      if (r.contains("detection")) {
        const json& d = r["detection"];
        const char* ks = d.contains("_score") ? "_score" : "score";
        if (d.contains(ks)) f.confidence = clamp01(rd.number(d[ks], fp + ".detection." + ks));
        const char* kb = d.contains("_box") ? "_box" : "box";
        if (d.contains(kb)) {
          const json& b = d[kb];
          const std::string bp = fp + ".detection." + kb;
          if (!b.is_object()) rd.fail(bp, "expected an object with x, y, width and height");
          // Either spelling (JSON.stringify's "_x" or plain "x"); neither is an error naming
          // the field, never a look-up of a key that is not there.
          auto num = [&](const char* a, const char* b2) -> double {
            if (b.contains(a)) return rd.number(b[a], bp + "." + a);
            if (b.contains(b2)) return rd.number(b[b2], bp + "." + b2);
            rd.fail(bp + "." + b2, "missing");
          };
          f.box =
              Box{num("_x", "x"), num("_y", "y"), num("_width", "width"), num("_height", "height")};
        }
      }
      const Box box = f.box ? *f.box : Box::around(f.points);
      int id = -1;
      if (r.contains("id")) {
        id = rd.wholeNumber(r["id"], fp + ".id", 0, kMaxIndex);
      } else {
        double best = 0.2;
        for (const auto& [cand, b] : lastBox) {
          if (std::find(usedIds.begin(), usedIds.end(), cand) != usedIds.end()) continue;
          const double v = box.iou(b);
          if (v > best) {
            best = v;
            id = cand;
          }
        }
        if (id < 0) id = nextId;
      }
      if (std::find(usedIds.begin(), usedIds.end(), id) != usedIds.end())
        rd.fail(fp + ".id", "face id " + std::to_string(id) + " appears twice in one frame");
      usedIds.push_back(id);
      nextId = std::max(nextId, id + 1);
      lastBox[id] = box;
      FaceTrack& face = faceWithId(t, id);
      if (!face.frames.empty() && face.frames.back().index >= index)
        rd.fail(p + ".frame", "frame numbers must increase");
      face.frames.push_back(std::move(f));
    }
  }
  finishTrack(t, o);
  validateTrack(t, file);
  return t;
}

}  // namespace

Track parseFaceApi(const std::string& text, const std::string& file, const ImportOptions& o) {
  return detail::guardJson(file, [&] { return parseFaceApiBody(text, file, o); });
}

Track importFaceApi(const std::filesystem::path& path, const ImportOptions& o) {
  return parseFaceApi(readTextFile(path), path.string(), o);
}

Track importTrack(ImportKind kind, const std::filesystem::path& path, const ImportOptions& o) {
  switch (kind) {
    case ImportKind::OpenFace:
      return importOpenFace(path, o);
    case ImportKind::MediaPipe:
      return importMediaPipe(path, o);
    case ImportKind::Pts:
      return importPtsSequence(listPtsSequence(path), o);
    case ImportKind::FaceApi:
      return importFaceApi(path, o);
  }
  throw InvalidArgument("unknown import format");
}

}  // namespace persona
