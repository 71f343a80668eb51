#include "persona/track/track.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "core/json_fields.h"
#include "persona/core/error.h"
#include "persona/core/files.h"

namespace persona {

using nlohmann::json;

Box Box::scaled(double factor) const {
  const Point2 c = center();
  return {c.x() - width * factor / 2, c.y() - height * factor / 2, width * factor, height * factor};
}

double Box::iou(const Box& o) const {
  const double x0 = std::max(x, o.x), y0 = std::max(y, o.y);
  const double x1 = std::min(x + width, o.x + o.width), y1 = std::min(y + height, o.y + o.height);
  if (x1 <= x0 || y1 <= y0) return 0.0;
  const double inter = (x1 - x0) * (y1 - y0);
  return inter / (area() + o.area() - inter);
}

Box Box::around(const Points2& points) {
  if (points.empty()) return {};
  double x0 = points[0].x(), x1 = x0, y0 = points[0].y(), y1 = y0;
  for (const auto& p : points) {
    x0 = std::min(x0, p.x());
    x1 = std::max(x1, p.x());
    y0 = std::min(y0, p.y());
    y1 = std::max(y1, p.y());
  }
  return {x0, y0, x1 - x0, y1 - y0};
}

std::string_view toString(FrameSource s) {
  switch (s) {
    case FrameSource::Detected:
      return "detected";
    case FrameSource::Followed:
      return "followed";
    case FrameSource::Imported:
      return "imported";
  }
  return "imported";
}

int FaceTrack::successCount() const {
  return static_cast<int>(
      std::count_if(frames.begin(), frames.end(), [](const TrackFrame& f) { return f.success; }));
}

const TrackFrame* FaceTrack::find(int index) const {
  auto it = std::lower_bound(frames.begin(), frames.end(), index,
                             [](const TrackFrame& f, int i) { return f.index < i; });
  return it != frames.end() && it->index == index ? &*it : nullptr;
}

const FaceTrack* Track::findFace(int id) const {
  auto it =
      std::find_if(faces.begin(), faces.end(), [&](const FaceTrack& f) { return f.id == id; });
  return it != faces.end() ? &*it : nullptr;
}

void validateTrack(const Track& t, const std::string& file) {
  // The video: a rate that can turn indices into times, and no negative size (0: unknown).
  if (!(std::isfinite(t.video.fps) && t.video.fps > 0))
    throw FormatError("must be a positive number of frames per second", file, -1, "video.fps");
  if (t.video.width < 0) throw FormatError("must not be negative", file, -1, "video.width");
  if (t.video.height < 0) throw FormatError("must not be negative", file, -1, "video.height");
  if (t.video.frameCount < 0)
    throw FormatError("must not be negative", file, -1, "video.frame_count");
  for (std::size_t k = 0; k < t.faces.size(); ++k) {
    const FaceTrack& face = t.faces[k];
    for (std::size_t m = 0; m < k; ++m)
      if (t.faces[m].id == face.id)
        throw FormatError("two faces have id " + std::to_string(face.id), file, -1,
                          "faces[" + std::to_string(k) + "].id");
    int last = -1;
    for (std::size_t i = 0; i < face.frames.size(); ++i) {
      const TrackFrame& f = face.frames[i];
      const std::string field =
          "faces[" + std::to_string(k) + "].frames[" + std::to_string(i) + "]";
      if (f.index < 0) throw FormatError("negative frame index", file, -1, field + ".index");
      if (f.index <= last)
        throw FormatError("frame indices must increase (" + std::to_string(f.index) + " after " +
                              std::to_string(last) + ")",
                          file, -1, field + ".index");
      last = f.index;
      if (f.success && f.points.size() != static_cast<std::size_t>(ibug::kCount))
        throw FormatError("expected 68 points, found " + std::to_string(f.points.size()), file, -1,
                          field + ".points");
      if (!f.success && !f.points.empty())
        throw FormatError("a failed frame has no points", file, -1, field + ".points");
      for (const auto& p : f.points)
        if (!p.allFinite()) throw FormatError("point is not finite", file, -1, field + ".points");
      if (!(f.confidence >= 0.0 && f.confidence <= 1.0))
        throw FormatError("confidence must be in [0, 1]", file, -1, field + ".confidence");
      if (!f.pointConfidence.empty() && f.pointConfidence.size() != f.points.size())
        throw FormatError("point_confidence needs one value per point", file, -1,
                          field + ".point_confidence");
      for (double c : f.pointConfidence)
        if (!(c >= 0.0 && c <= 1.0))
          throw FormatError("point confidence must be in [0, 1]", file, -1,
                            field + ".point_confidence");
      if (!std::isfinite(f.time))
        throw FormatError("time is not finite", file, -1, field + ".time");
      if (!f.mesh.empty()) {
        if (!f.success) throw FormatError("a failed frame has no mesh", file, -1, field + ".mesh");
        if (t.meshScheme != kMediaPipeMeshScheme)
          throw FormatError("mesh points need mesh_scheme '" + std::string(kMediaPipeMeshScheme) +
                                "' (found '" + t.meshScheme + "')",
                            file, -1, field + ".mesh");
        if (f.mesh.size() != 478 && f.mesh.size() != 468)
          throw FormatError(
              "expected 478 (or 468) mesh points, found " + std::to_string(f.mesh.size()), file, -1,
              field + ".mesh");
        for (const auto& p : f.mesh)
          if (!p.allFinite()) throw FormatError("point is not finite", file, -1, field + ".mesh");
      }
      if (f.pose && !(f.pose->rotation.allFinite() &&
                      (!f.pose->translation || f.pose->translation->allFinite())))
        throw FormatError("pose is not finite", file, -1, field + ".pose");
    }
  }
}

namespace {
constexpr const char* kFormat = "persona-track";

double rounded(double v, double unit) { return std::round(v / unit) * unit; }

json boxJson(const Box& b) {
  return json::array(
      {rounded(b.x, 1e-3), rounded(b.y, 1e-3), rounded(b.width, 1e-3), rounded(b.height, 1e-3)});
}

json pointsJson(const Points2& points) {
  json xy = json::array();
  for (const auto& p : points) {
    xy.push_back(rounded(p.x(), 1e-3));
    xy.push_back(rounded(p.y(), 1e-3));
  }
  return xy;
}

using Reader = detail::JsonFields;
}  // namespace

std::string serializeTrack(const Track& t) {
  json faces = json::array();
  for (const FaceTrack& face : t.faces) {
    json frames = json::array();
    for (const TrackFrame& f : face.frames) {
      json jf = {{"index", f.index},
                 {"time", rounded(f.time, 1e-6)},
                 {"success", f.success},
                 {"confidence", rounded(f.confidence, 1e-4)},
                 {"source", toString(f.source)}};
      if (f.success) jf["points"] = pointsJson(f.points);
      if (!f.mesh.empty()) jf["mesh"] = pointsJson(f.mesh);
      if (!f.pointConfidence.empty()) {
        json pc = json::array();
        for (double c : f.pointConfidence) pc.push_back(rounded(c, 1e-4));
        jf["point_confidence"] = pc;
      }
      if (f.pose) {
        json pose = {
            {"rotation", {f.pose->rotation.x(), f.pose->rotation.y(), f.pose->rotation.z()}}};
        if (const auto& tr = f.pose->translation) pose["translation"] = {tr->x(), tr->y(), tr->z()};
        if (!f.pose->source.empty()) pose["source"] = f.pose->source;
        jf["pose"] = std::move(pose);
      }
      if (f.box) jf["box"] = boxJson(*f.box);
      frames.push_back(std::move(jf));
    }
    faces.push_back({{"id", face.id}, {"label", face.label}, {"frames", std::move(frames)}});
  }
  json j = {{"format", kFormat},
            {"version", Track::kFormatVersion},
            {"tracker", t.tracker},
            {"video",
             {{"path", t.video.path},
              {"fps", t.video.fps},
              {"width", t.video.width},
              {"height", t.video.height},
              {"frame_count", t.video.frameCount}}},
            {"faces", std::move(faces)}};
  if (!t.meshScheme.empty()) j["mesh_scheme"] = t.meshScheme;
  if (!t.incomplete.empty()) j["incomplete"] = t.incomplete;
  if (!t.calibration.empty()) j["calibration"] = t.calibration;
  return detail::dumpJson(j) + "\n";
}

namespace {
Track parseTrackBody(const std::string& text, const std::string& file) {
  const json j = detail::parseJson(text, file, "not valid JSON (corrupt or truncated track?)");
  const Reader rd{file};
  if (!j.is_object() || !j.contains("format") || j["format"] != kFormat)
    throw FormatError("not a landmark track (format is not 'persona-track')", file);
  rd.version(rd.at(j, "version", ""), Track::kFormatVersion, "track");
  Track t;
  t.tracker = rd.string(rd.at(j, "tracker", ""), "tracker");
  const json& v = rd.at(j, "video", "");
  t.video.path = rd.string(rd.at(v, "path", "video."), "video.path");
  t.video.fps = rd.number(rd.at(v, "fps", "video."), "video.fps");
  t.video.width = rd.integer(rd.at(v, "width", "video."), "video.width", 0);
  t.video.height = rd.integer(rd.at(v, "height", "video."), "video.height", 0);
  t.video.frameCount = rd.integer(rd.at(v, "frame_count", "video."), "video.frame_count", 0);
  if (j.contains("incomplete")) t.incomplete = rd.string(j["incomplete"], "incomplete");
  if (j.contains("mesh_scheme")) t.meshScheme = rd.string(j["mesh_scheme"], "mesh_scheme");
  if (j.contains("calibration")) t.calibration = rd.string(j["calibration"], "calibration");
  const json& faces = rd.at(j, "faces", "");
  if (!faces.is_array()) rd.fail("faces", "not a list");
  for (std::size_t k = 0; k < faces.size(); ++k) {
    const std::string fp = "faces[" + std::to_string(k) + "].";
    const json& jface = faces[k];
    FaceTrack face;
    face.id = rd.integer(rd.at(jface, "id", fp), fp + "id");
    face.label = rd.string(rd.at(jface, "label", fp), fp + "label");
    const json& frames = rd.at(jface, "frames", fp);
    if (!frames.is_array()) rd.fail(fp + "frames", "not a list");
    face.frames.reserve(frames.size());
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const std::string p = fp + "frames[" + std::to_string(i) + "].";
      const json& jf = frames[i];
      TrackFrame f;
      f.index = rd.integer(rd.at(jf, "index", p), p + "index", 0);
      f.time = rd.number(rd.at(jf, "time", p), p + "time");
      const json& ok = rd.at(jf, "success", p);
      if (!ok.is_boolean()) rd.fail(p + "success", "not true/false");
      f.success = ok.get<bool>();
      f.confidence = rd.number(rd.at(jf, "confidence", p), p + "confidence");
      const std::string src = rd.string(rd.at(jf, "source", p), p + "source");
      if (src == "detected")
        f.source = FrameSource::Detected;
      else if (src == "followed")
        f.source = FrameSource::Followed;
      else if (src == "imported")
        f.source = FrameSource::Imported;
      else
        rd.fail(p + "source", "unknown source '" + src + "'");
      auto readPoints = [&](const char* key, Points2& out) {
        const auto xy = rd.numbers(jf[key], p + key);
        if (xy.size() % 2) rd.fail(p + key, "odd number of coordinates");
        for (std::size_t m = 0; m + 1 < xy.size(); m += 2) out.emplace_back(xy[m], xy[m + 1]);
      };
      if (jf.contains("points"))
        readPoints("points", f.points);
      else if (f.success)
        rd.fail(p + "points", "missing");
      if (jf.contains("mesh")) readPoints("mesh", f.mesh);
      if (jf.contains("point_confidence"))
        f.pointConfidence = rd.numbers(jf["point_confidence"], p + "point_confidence");
      if (jf.contains("pose")) {
        const json& jp = jf["pose"];
        const auto r = rd.numbers(rd.at(jp, "rotation", p + "pose."), p + "pose.rotation");
        if (r.size() != 3) rd.fail(p + "pose.rotation", "expected 3 numbers");
        HeadPose pose;
        pose.rotation = {r[0], r[1], r[2]};
        if (jp.contains("translation")) {
          const auto tr = rd.numbers(jp["translation"], p + "pose.translation");
          if (tr.size() != 3) rd.fail(p + "pose.translation", "expected 3 numbers");
          pose.translation = Eigen::Vector3d(tr[0], tr[1], tr[2]);
        }
        if (jp.contains("source")) pose.source = rd.string(jp["source"], p + "pose.source");
        f.pose = std::move(pose);
      }
      if (jf.contains("box")) {
        const auto b = rd.numbers(jf["box"], p + "box");
        if (b.size() != 4) rd.fail(p + "box", "expected [x, y, width, height]");
        f.box = Box{b[0], b[1], b[2], b[3]};
      }
      face.frames.push_back(std::move(f));
    }
    t.faces.push_back(std::move(face));
  }
  validateTrack(t, file);
  return t;
}
}  // namespace

Track parseTrack(const std::string& text, const std::string& file) {
  return detail::guardJson(file, [&] { return parseTrackBody(text, file); });
}

Track readTrack(const std::filesystem::path& path) {
  return parseTrack(readTextFile(path), path.string());
}

void writeTrack(const std::filesystem::path& path, const Track& t) {
  validateTrack(t, path.string());
  if (path.has_parent_path()) ensureDirectory(path.parent_path());
  writeFileAtomic(path, serializeTrack(t));
}

}  // namespace persona
