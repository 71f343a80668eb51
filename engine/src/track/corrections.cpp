#include "persona/track/corrections.h"

#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <tuple>

#include "core/json_fields.h"
#include "persona/core/error.h"
#include "persona/core/files.h"

namespace persona {

using nlohmann::json;

namespace {
constexpr const char* kFormat = "persona-track-corrections";

std::string pointField(std::size_t i, const char* key) {
  return "points[" + std::to_string(i) + "]." + key;
}
}  // namespace

void validateCorrections(const TrackCorrections& c, const std::string& file) {
  if (c.falloff < 0) throw FormatError("must not be negative", file, -1, "falloff");
  std::set<std::tuple<int, int, int>> seen;
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    const TrackCorrection& p = c.points[i];
    if (p.face < 0) throw FormatError("must not be negative", file, -1, pointField(i, "face"));
    if (p.frame < 0) throw FormatError("must not be negative", file, -1, pointField(i, "frame"));
    if (p.point < 0 || p.point >= ibug::kCount)
      throw FormatError("landmark index " + std::to_string(p.point) + " is not one of the 68 (0.." +
                            std::to_string(ibug::kCount - 1) + ")",
                        file, -1, pointField(i, "point"));
    if (!p.position.allFinite())
      throw FormatError("not finite", file, -1, pointField(i, "position"));
    if (!seen.insert({p.face, p.frame, p.point}).second)
      throw FormatError("face " + std::to_string(p.face) + ", frame " + std::to_string(p.frame) +
                            ", point " + std::to_string(p.point) + " is corrected twice",
                        file, -1, pointField(i, "point"));
  }
}

std::string serializeCorrections(const TrackCorrections& c) {
  json points = json::array();
  for (const TrackCorrection& p : c.points) {
    json jp = {{"face", p.face},
               {"frame", p.frame},
               {"point", p.point},
               {"position", {p.position.x(), p.position.y()}}};
    if (!p.author.empty()) jp["author"] = p.author;
    if (!p.at.empty()) jp["at"] = p.at;
    points.push_back(std::move(jp));
  }
  const json j = {{"format", kFormat},
                  {"version", TrackCorrections::kFormatVersion},
                  {"track", c.track},
                  {"falloff", c.falloff},
                  {"points", std::move(points)}};
  return detail::dumpJson(j, 1) + "\n";
}

TrackCorrections parseCorrections(const std::string& text, const std::string& file) {
  return detail::guardJson(file, [&] {
    const json j = detail::parseJson(text, file);
    const detail::JsonFields rd{file};
    rd.formatVersion(j, kFormat, TrackCorrections::kFormatVersion, "track corrections");
    TrackCorrections c;
    if (j.contains("track")) c.track = rd.string(j["track"], "track");
    if (j.contains("falloff")) c.falloff = rd.integer(j["falloff"], "falloff", 0);
    const json& points = rd.at(j, "points", "");
    if (!points.is_array()) rd.fail("points", "not a list");
    for (std::size_t i = 0; i < points.size(); ++i) {
      const std::string p = "points[" + std::to_string(i) + "].";
      const json& jp = points[i];
      TrackCorrection tc;
      tc.face = rd.integer(rd.at(jp, "face", p), p + "face", 0);
      tc.frame = rd.integer(rd.at(jp, "frame", p), p + "frame", 0);
      tc.point = rd.integer(rd.at(jp, "point", p), p + "point", 0, ibug::kCount - 1);
      tc.position = rd.vector<2>(rd.at(jp, "position", p), p + "position");
      if (jp.contains("author")) tc.author = rd.string(jp["author"], p + "author");
      if (jp.contains("at")) tc.at = rd.string(jp["at"], p + "at");
      c.points.push_back(std::move(tc));
    }
    validateCorrections(c, file);
    return c;
  });
}

TrackCorrections readCorrections(const std::filesystem::path& path) {
  TrackCorrections c = parseCorrections(readTextFile(path), path.string());
  c.file = path.string();
  return c;
}

void writeCorrections(const std::filesystem::path& path, const TrackCorrections& c) {
  validateCorrections(c, path.string());
  if (path.has_parent_path()) ensureDirectory(path.parent_path());
  writeFileAtomic(path, serializeCorrections(c));
}

namespace {
struct Key {
  int frame;
  Point2 offset;    // corrected − tracked
  Point2 position;  // the corrected position itself (exact at the keyframe)
};

// The offset of a point at frame `index` given its keyframes (sorted by frame); nullopt when
// it is outside every keyframe's reach. `exact` is set at a keyframe.
std::optional<Point2> offsetAt(const std::vector<Key>& keys, int index, int falloff,
                               const Key** exact) {
  *exact = nullptr;
  auto after = std::lower_bound(keys.begin(), keys.end(), index,
                                [](const Key& k, int i) { return k.frame < i; });
  if (after != keys.end() && after->frame == index) {
    *exact = &*after;
    return after->offset;
  }
  const auto fade = [&](const Key& k, int distance) -> std::optional<Point2> {
    if (distance >= falloff) return std::nullopt;
    return k.offset * (1.0 - static_cast<double>(distance) / falloff);
  };
  if (after == keys.begin()) return fade(*after, after->frame - index);
  const Key& before = *std::prev(after);
  if (after == keys.end()) return fade(before, index - before.frame);
  const double t =
      static_cast<double>(index - before.frame) / static_cast<double>(after->frame - before.frame);
  return before.offset + (after->offset - before.offset) * t;
}
}  // namespace

Track correctTrack(const Track& track, const TrackCorrections& corrections,
                   CorrectionSummary* summary) {
  const std::string file = corrections.file.empty() ? "corrections" : corrections.file;
  validateCorrections(corrections, file);
  Track out = track;
  // Per face (index into out.faces) and point, its keyframes sorted by frame.
  std::map<std::size_t, std::map<int, std::vector<Key>>> keys;
  std::set<std::pair<int, int>> keyframes;
  for (std::size_t i = 0; i < corrections.points.size(); ++i) {
    const TrackCorrection& c = corrections.points[i];
    const FaceTrack* face = track.findFace(c.face);
    if (!face)
      throw FormatError("the track has no face " + std::to_string(c.face), file, -1,
                        pointField(i, "face"));
    if (track.video.frameCount > 0 && c.frame >= track.video.frameCount)
      throw FormatError("frame " + std::to_string(c.frame) + " is beyond the video's " +
                            std::to_string(track.video.frameCount) + " frames",
                        file, -1, pointField(i, "frame"));
    const TrackFrame* f = face->find(c.frame);
    if (!f || !f->success)
      throw FormatError(
          "face " + std::to_string(c.face) + " is not tracked on frame " + std::to_string(c.frame),
          file, -1, pointField(i, "frame"));
    const std::size_t k = static_cast<std::size_t>(face - track.faces.data());
    keys[k][c.point].push_back({c.frame, c.position - f->points[c.point], c.position});
    keyframes.insert({c.face, c.frame});
  }
  CorrectionSummary s;
  s.keyframes = static_cast<int>(keyframes.size());
  s.points = static_cast<int>(corrections.points.size());
  for (auto& [k, byPoint] : keys) {
    for (auto& [point, list] : byPoint)
      std::sort(list.begin(), list.end(),
                [](const Key& a, const Key& b) { return a.frame < b.frame; });
    for (TrackFrame& frame : out.faces[k].frames) {
      if (!frame.success) continue;
      bool moved = false;
      for (const auto& [point, list] : byPoint) {
        const Key* exact = nullptr;
        const auto offset = offsetAt(list, frame.index, corrections.falloff, &exact);
        if (!offset) continue;
        Point2& p = frame.points[static_cast<std::size_t>(point)];
        p = exact ? exact->position : Point2(p + *offset);
        moved = true;
      }
      s.frames += moved;
    }
  }
  if (summary) *summary = s;
  return out;
}

}  // namespace persona
