#include "persona/persona/classify_track.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>

#include "../core/json_fields.h"
#include "persona/core/classes.h"
#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/core/text.h"
#include "persona/learn/components.h"
#include "persona_internal.h"

namespace persona {

namespace {
constexpr const char* kFormat = "persona-classification";
constexpr int kVersion = 1;

double round4(double v) { return std::round(v * 1e4) / 1e4; }

bool classHasAu(const std::string& label, std::initializer_list<int> aus) {
  const std::string c1 = label.substr(0, label.find('/'));
  const ExpressionClass* c = findClass(c1);
  if (!c) return false;
  const std::vector<int> has = actionUnitsOf(*c);
  return std::any_of(aus.begin(), aus.end(),
                     [&](int au) { return std::find(has.begin(), has.end(), au) != has.end(); });
}

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char ch : s) out += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return out + "\"";
}
}  // namespace

bool classOpensMouth(const std::string& label) { return classHasAu(label, {25, 26, 27}); }
bool classRaisesBrows(const std::string& label) { return classHasAu(label, {1, 2}); }

std::vector<std::string> classesWithLipsApart(const std::vector<ScanResult>& scans) {
  std::map<std::string, std::vector<double>> gaps;
  for (const ScanResult& s : scans) {
    if (s.status != ScanStatus::Accepted || s.landmarksImage.size() != ibug::kCount ||
        !findClass(s.className))
      continue;
    const double eyes = ibug::outerEyeDistance(s.landmarksImage);
    if (eyes > 0) gaps[s.className].push_back(100.0 * ibug::innerLipGap(s.landmarksImage) / eyes);
  }
  const auto neutral = gaps.find("N");
  if (neutral == gaps.end()) return {};
  const double closed = *std::max_element(neutral->second.begin(), neutral->second.end());
  std::vector<std::string> out;
  for (auto& [name, v] : gaps) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    if (v[v.size() / 2] > closed) out.push_back(name);
  }
  return out;
}
bool classClosesEyes(const std::string& label) { return classHasAu(label, {43}); }

void ClassifyTrackOptions::check() const {
  if (!(neutralMaxSpread > 0.0)) throw InvalidArgument("neutralMaxSpread: must be positive");
  if (!(autoNeutral.window > 0.0)) throw InvalidArgument("autoNeutral.window: must be positive");
  if (!(autoNeutral.calmQuantile >= 0.0 && autoNeutral.calmQuantile <= 1.0))
    throw InvalidArgument("autoNeutral.calmQuantile: must be in [0, 1]");
  if (!(autoNeutral.closedQuantile >= 0.0 && autoNeutral.closedQuantile <= 1.0))
    throw InvalidArgument("autoNeutral.closedQuantile: must be in [0, 1]");
}

TrackClassification classifyTrack(const FrameClassifier& classifier, const Track& track,
                                  const ClassifyTrackOptions& o, const Progress& progress) {
  o.check();
  const Model& model = classifier.model();
  TrackClassification out;
  out.modelIdentity = modelIdentity(model);
  out.video = track.video.path;
  out.registration = o.registration;
  for (const auto& c : model.components) {
    out.components.push_back(c.component);
    out.classes.push_back(c.classes);
  }
  std::vector<const FaceTrack*> faces;
  if (o.face >= 0)
    faces.push_back(&detail::selectFace(track, o.face, ""));
  else
    for (const auto& f : track.faces) faces.push_back(&f);
  std::size_t total = 0, done = 0;
  for (const FaceTrack* f : faces) total += f->frames.size();
  for (const FaceTrack* face : faces) {
    ClassifiedFace cf;
    cf.id = face->id;
    cf.label = face->label;
    if (face->successCount() == 0) {
      out.warnings.push_back("face " + std::to_string(face->id) +
                             " has no tracked frame: nothing classified");
      for (const auto& t : face->frames) {
        ClassifiedFrame fr;
        fr.index = t.index;
        fr.time = t.time;
        cf.frames.push_back(std::move(fr));
      }
      out.faces.push_back(std::move(cf));
      continue;
    }
    const RegisteredFace reg = registerFace(*face, track.video, model.reference, o.registration);
    cf.neutral = estimateNeutral(*face, reg, o.neutral, o.neutralMaxSpread, o.autoNeutral);
    if (!cf.neutral.warning.empty()) out.warnings.push_back(cf.neutral.warning);
    const Points2& neutral = cf.neutral.info.points;
    cf.frames.resize(face->frames.size());
    for (std::size_t i = 0; i < face->frames.size(); ++i, ++done) {
      if (done % 1024 == 0) {
        progress.throwIfCancelled();
        progress.report(
            static_cast<double>(done) / static_cast<double>(std::max<std::size_t>(total, 1)),
            "classifying frames");
      }
      const TrackFrame& t = face->frames[i];
      ClassifiedFrame& fr = cf.frames[i];
      fr.index = t.index;
      fr.time = t.time;
      fr.tracked = t.success;
      if (!t.success) continue;
      fr.registered = reg.points[i];
      fr.pose = reg.pose[i];
      fr.poseEstimated = reg.poseEstimated[i];
      fr.components.resize(model.components.size());
      for (std::size_t k = 0; k < model.components.size(); ++k)
        classifier.componentScores(k, reg.points[i], neutral, fr.components[k].scores);
      interpretFrame(model, fr.components);
    }
    out.faces.push_back(std::move(cf));
  }
  progress.report(1.0, "classified");
  return out;
}

std::string serializeClassification(const TrackClassification& c) {
  using nlohmann::json;
  json faces = json::array();
  for (const auto& f : c.faces) {
    json frames = json::array();
    for (const auto& fr : f.frames) {
      json j = {{"index", fr.index}, {"time", fr.time}, {"tracked", fr.tracked}};
      if (fr.tracked) {
        if (fr.pose) {
          const Eigen::Vector3d ypr = fr.pose->yawPitchRollDegrees();
          j["pose"] = {{"yaw", round4(ypr.x())},
                       {"pitch", round4(ypr.y())},
                       {"roll", round4(ypr.z())},
                       {"source", fr.poseEstimated ? "estimated" : "track"}};
        }
        json comps = json::array();
        for (std::size_t k = 0; k < fr.components.size(); ++k) {
          const ClassifiedComponent& cc = fr.components[k];
          const auto& in = cc.interpretation;
          json scores = json::array();
          for (double s : cc.scores) scores.push_back(round4(s));
          comps.push_back({{"class", in.label},
                           {"kind", toString(in.kind)},
                           {"first", in.first >= 0 ? c.classes[k][in.first] : ""},
                           {"second", in.second >= 0 ? c.classes[k][in.second] : ""},
                           {"scores", scores}});
          if (in.agreed) comps.back()["agreed"] = true;
        }
        j["components"] = comps;
      }
      frames.push_back(j);
    }
    const NeutralEstimate& n = f.neutral;
    faces.push_back({{"id", f.id},
                     {"label", f.label},
                     {"neutral",
                      {{"rule", n.info.rule},
                       {"frames", n.info.frames},
                       {"confidence", round4(n.confidence)},
                       {"plausible", n.plausible},
                       {"motion", round4(n.motion)},
                       {"lip_gap", round4(n.lipGap)},
                       {"distance", round4(n.distance)},
                       {"warning", n.warning}}},
                     {"frames", frames}});
  }
  json comps = json::array();
  for (std::size_t k = 0; k < c.components.size(); ++k)
    comps.push_back({{"name", c.components[k]}, {"classes", c.classes[k]}});
  json j = {{"format", kFormat},
            {"version", kVersion},
            {"model", {{"identity", c.modelIdentity}, {"path", c.modelPath}}},
            {"track", c.trackPath},
            {"video", c.video},
            {"registration", toString(c.registration)},
            {"components", comps},
            {"warnings", c.warnings},
            {"faces", faces}};
  return detail::dumpJson(j, 1) + "\n";
}

std::string classificationCsv(const TrackClassification& c) {
  std::string out =
      "face,frame,time,tracked,yaw,pitch,roll,pose_source,neutral_rule,neutral_frames";
  for (std::size_t k = 0; k < c.components.size(); ++k) {
    const std::string& n = c.components[k];
    out += "," + n + "_class," + n + "_kind," + n + "_score";
    for (const auto& cls : c.classes[k]) out += "," + n + ":" + cls;
  }
  out += "\n";
  char b[64];
  for (const auto& f : c.faces) {
    const std::string nf = text::joinIntegers(f.neutral.info.frames, " ");
    for (const auto& fr : f.frames) {
      std::snprintf(b, sizeof b, "%d,%d,%.6g,%d", f.id, fr.index, fr.time, fr.tracked ? 1 : 0);
      out += b;
      if (fr.pose) {
        const Eigen::Vector3d ypr = fr.pose->yawPitchRollDegrees();
        std::snprintf(b, sizeof b, ",%.4f,%.4f,%.4f,%s", ypr.x(), ypr.y(), ypr.z(),
                      fr.poseEstimated ? "estimated" : "track");
        out += b;
      } else {
        out += ",,,,";
      }
      out += "," + f.neutral.info.rule + "," + nf;
      for (std::size_t k = 0; k < c.components.size(); ++k) {
        if (!fr.tracked) {
          out += ",,,";
          for (std::size_t s = 0; s < c.classes[k].size(); ++s) out += ",";
          continue;
        }
        const ClassifiedComponent& cc = fr.components[k];
        const auto& in = cc.interpretation;
        out += "," + csvField(in.label) + "," + std::string(toString(in.kind));
        if (in.first >= 0) {
          std::snprintf(b, sizeof b, ",%.4f", cc.scores[in.first]);
          out += b;
        } else {
          out += ",";
        }
        for (double s : cc.scores) {
          std::snprintf(b, sizeof b, ",%.4f", s);
          out += b;
        }
      }
      out += "\n";
    }
  }
  return out;
}

// ------------------------------------------------------------------ judging
std::vector<FrameLabel> readFrameLabels(const std::filesystem::path& path) {
  const std::string content = readTextFile(path, kMaxLandmarkFileBytes);
  const std::string file = path.string();
  std::vector<FrameLabel> out;
  int line = 0;
  std::vector<std::string> header;
  for (std::string_view raw : text::split(content, '\n')) {
    ++line;
    std::string row(raw);
    if (!row.empty() && row.back() == '\r') row.pop_back();
    if (row.empty()) continue;
    std::vector<std::string> cells;
    for (std::string_view c : text::split(row, ',')) cells.emplace_back(c);
    if (header.empty()) {
      header = cells;
      for (const char* need : {"frame", "face", "mouth", "brows", "eyes", "split"})
        if (std::find(header.begin(), header.end(), need) == header.end())
          throw FormatError(std::string("header has no column '") + need + "'", file, 1);
      continue;
    }
    if (cells.size() != header.size())
      throw FormatError("expected " + std::to_string(header.size()) + " columns, found " +
                            std::to_string(cells.size()),
                        file, line);
    FrameLabel l;
    for (std::size_t k = 0; k < header.size(); ++k) {
      const std::string& h = header[k];
      const std::string& v = cells[k];
      auto whole = [&](int& into) {
        char* end = nullptr;
        const long n = std::strtol(v.c_str(), &end, 10);
        if (v.empty() || *end != '\0' || n < 0 || n > 100000000)
          throw FormatError("column '" + h + "': not a frame or face number: '" + v + "'", file,
                            line);
        into = static_cast<int>(n);
      };
      auto oneOf = [&](std::string& into, const char* a, const char* b) {
        if (!v.empty() && v != a && v != b)
          throw FormatError(
              "column '" + h + "': expected '" + a + "', '" + b + "' or empty, found '" + v + "'",
              file, line);
        into = v;
      };
      if (h == "frame")
        whole(l.frame);
      else if (h == "face")
        whole(l.face);
      else if (h == "mouth")
        oneOf(l.mouth, "open", "closed");
      else if (h == "brows")
        oneOf(l.brows, "raised", "not_raised");
      else if (h == "eyes")
        oneOf(l.eyes, "open", "closed");
      else if (h == "split")
        oneOf(l.split, "tune", "test");
    }
    out.push_back(l);
  }
  if (header.empty()) throw FormatError("no header row", file);
  return out;
}

namespace {
double meanY(const Points2& p, int first, int last) {
  double s = 0;
  for (int i = first; i <= last; ++i) s += p[i].y();
  return s / (last - first + 1);
}
double browHeight(const Points2& p) {
  return meanY(p, ibug::kRightBrowFirst, ibug::kLeftBrowLast) -
         meanY(p, ibug::kRightEyeOuter, ibug::kLeftEyeOuter);
}
double lidOpening(const Points2& p) {
  return ((p[37] - p[41]).norm() + (p[38] - p[40]).norm() + (p[43] - p[47]).norm() +
          (p[44] - p[46]).norm()) /
         4.0;
}

struct Sample {
  bool truth = false;  // the label says open / raised / closed
  bool call = false;   // the classifier's call
  bool unknown = false;
  double value = 0.0;  // the baseline's measure
  bool tune = false;
};
}  // namespace

Judgement judgeClassification(const TrackClassification& c, const std::vector<FrameLabel>& labels,
                              const std::vector<std::string>& openClasses) {
  Judgement j;
  auto opens = [&](const std::string& label) {
    const std::string c1 = label.substr(0, label.find('/'));
    return classOpensMouth(c1) ||
           std::find(openClasses.begin(), openClasses.end(), c1) != openClasses.end();
  };
  auto componentIndex = [&](const char* name) {
    const auto it = std::find(c.components.begin(), c.components.end(), name);
    return it == c.components.end() ? -1 : static_cast<int>(it - c.components.begin());
  };
  const int mouth = componentIndex("mouth");
  const int brows[2] = {componentIndex("right_brow"), componentIndex("left_brow")};
  const int eyes[2] = {componentIndex("right_eye"), componentIndex("left_eye")};
  std::map<std::string, std::vector<Sample>> samples;
  for (const FrameLabel& l : labels) {
    const ClassifiedFace* face = nullptr;
    for (const auto& f : c.faces)
      if (f.id == l.face) face = &f;
    const ClassifiedFrame* fr = nullptr;
    if (face)
      for (const auto& x : face->frames)
        if (x.index == l.frame) fr = &x;
    if (!fr || !fr->tracked) {
      ++j.untracked;
      continue;
    }
    const Points2& n = face->neutral.info.points;
    const double unit = 100.0 / ibug::outerEyeDistance(n);
    const Points2& p = fr->registered;
    auto first = [&](int k) {
      const Interpretation& in = fr->components[static_cast<std::size_t>(k)].interpretation;
      return in.first >= 0 ? c.classes[static_cast<std::size_t>(k)][in.first] : std::string();
    };
    auto unknown = [&](int k) {
      return fr->components[static_cast<std::size_t>(k)].interpretation.kind ==
             Interpretation::Kind::Unknown;
    };
    const bool tune = l.split == "tune";
    if (!l.mouth.empty() && mouth >= 0)
      samples["mouth"].push_back({l.mouth == "open", opens(first(mouth)), unknown(mouth),
                                  unit * (ibug::innerLipGap(p) - ibug::innerLipGap(n)), tune});
    if (!l.brows.empty() && brows[0] >= 0 && brows[1] >= 0)
      samples["brows"].push_back(
          {l.brows == "raised",
           classRaisesBrows(first(brows[0])) || classRaisesBrows(first(brows[1])),
           unknown(brows[0]) && unknown(brows[1]), unit * (browHeight(p) - browHeight(n)), tune});
    if (!l.eyes.empty() && eyes[0] >= 0 && eyes[1] >= 0)
      samples["eyes"].push_back(
          {l.eyes == "closed", classClosesEyes(first(eyes[0])) || classClosesEyes(first(eyes[1])),
           unknown(eyes[0]) && unknown(eyes[1]), unit * (lidOpening(n) - lidOpening(p)), tune});
  }
  const std::map<std::string, std::pair<std::string, std::string>> names = {
      {"mouth", {"open", "closed"}},
      {"brows", {"raised", "not_raised"}},
      {"eyes", {"closed", "open"}}};
  for (const char* attribute : {"mouth", "brows", "eyes"}) {
    const std::vector<Sample>& v = samples[attribute];
    // Threshold: value > t calls the attribute; the t agreeing best with the tune split.
    std::vector<double> cand = {-1e300};
    for (const auto& s : v)
      if (s.tune) cand.push_back(s.value);
    std::sort(cand.begin(), cand.end());
    double bestT = cand.front();
    int best = -1, tunePositive = 0, tuneCount = 0;
    for (const auto& s : v)
      if (s.tune) {
        ++tuneCount;
        tunePositive += s.truth;
      }
    for (std::size_t k = 0; k < cand.size(); ++k) {
      // Midpoints between tune values, and one unit below the lowest (every frame called) and
      // above the highest (none called).
      const double t = k == 0 && cand.size() > 1 ? cand[1] - 1.0
                       : k + 1 < cand.size()     ? 0.5 * (cand[k] + cand[k + 1])
                                                 : cand[k] + 1.0;
      int agree = 0;
      for (const auto& s : v)
        if (s.tune) agree += (s.value > t) == s.truth;
      if (agree > best) {
        best = agree;
        bestT = t;
      }
    }
    const bool majority = 2 * tunePositive >= tuneCount;
    for (const char* split : {"tune", "test"}) {
      Agreement a;
      a.attribute = attribute;
      a.split = split;
      a.threshold = bestT;
      a.majority = majority ? names.at(attribute).first : names.at(attribute).second;
      for (const auto& s : v) {
        if (s.tune != (std::string(split) == "tune")) continue;
        ++a.frames;
        a.classifier += s.call == s.truth;
        a.baseline += (s.value > bestT) == s.truth;
        a.constant += majority == s.truth;
        a.unknown += s.unknown;
      }
      j.rows.push_back(a);
    }
  }
  return j;
}

OverlayCaptions readClassificationCaptions(const std::filesystem::path& path) {
  const std::string file = path.string();
  const nlohmann::json j = detail::parseJson(
      readTextFile(path), file, "not a classification file (corrupt or truncated JSON)");
  return detail::guardJson(file, [&] {
    if (!j.is_object() || j.value("format", std::string()) != kFormat)
      throw FormatError(
          std::string("not a classification file (expected format \"") + kFormat + "\")", file, -1,
          "format");
    const int version = j.at("version").get<int>();
    if (version > kVersion)
      throw VersionError("written by a newer version (" + std::to_string(version) +
                             "; this one reads up to " + std::to_string(kVersion) + ")",
                         file, -1, "version");
    std::vector<std::string> names;
    for (const auto& c : j.at("components")) names.push_back(c.at("name").get<std::string>());
    auto at = [&](const char* n) {
      return static_cast<int>(std::find(names.begin(), names.end(), n) - names.begin());
    };
    const int mouth = at("mouth"), right = at("right_brow"), left = at("left_brow");
    OverlayCaptions out;
    for (const auto& face : j.at("faces")) {
      const int id = face.at("id").get<int>();
      for (const auto& fr : face.at("frames")) {
        if (!fr.value("tracked", false)) continue;
        const auto& comps = fr.at("components");
        auto call = [&](int k) {
          if (k >= static_cast<int>(comps.size())) return std::string("-");
          const auto& c = comps.at(static_cast<std::size_t>(k));
          return c.at("kind").get<std::string>() == "unknown"
                     ? "?" + c.at("first").get<std::string>()
                     : c.at("class").get<std::string>();
        };
        out[{id, fr.at("index").get<int>()}] = {"mouth " + call(mouth),
                                                "brows " + call(right) + " | " + call(left)};
      }
    }
    return out;
  });
}

}  // namespace persona
