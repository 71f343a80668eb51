#include "persona/persona/evaluate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>

#include "core/json_fields.h"
#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/geometry/hausdorff.h"
#include "persona/persona/build.h"

namespace persona {

using nlohmann::json;

namespace {

// Running sums of one group; finish() turns them into the means.
struct Accumulator {
  EvaluationStats s;
  double sumUser = 0.0, sumPersona = 0.0, sumRatio = 0.0;
  void add(const EvaluatedComponent& e) {
    ++s.frames;
    s.correct += e.correct;
    s.lenient += e.lenient;
    s.matched += e.matched;
    if (!e.hasRatio) return;
    ++s.paired;
    sumUser += e.mhdUser;
    sumPersona += e.mhdPersona;
    sumRatio += e.ratio;
  }
  EvaluationStats finish() const {
    EvaluationStats out = s;
    if (s.paired) {
      out.meanUser = sumUser / s.paired;
      out.meanPersona = sumPersona / s.paired;
      out.meanRatio = sumRatio / s.paired;
      out.ratioOfMeans = sumUser > 0 ? sumPersona / sumUser : 0.0;
    }
    return out;
  }
};

Points3 select(const Points3& mask, const std::vector<int>& vertices) {
  Points3 out;
  out.reserve(vertices.size());
  for (int v : vertices) out.push_back(mask.at(static_cast<std::size_t>(v)));
  return out;
}

std::string principal(const std::string& label) { return label.substr(0, label.find('/')); }

double round4(double v) { return std::round(v * 1e4) / 1e4; }

json statsJson(const EvaluationStats& s) {
  return {{"frames", s.frames},
          {"accuracy", round4(s.accuracy())},
          {"lenient_accuracy", round4(s.lenientAccuracy())},
          {"matched", s.matched},
          {"paired", s.paired},
          {"mhd_user", round4(s.meanUser)},
          {"mhd_persona", round4(s.meanPersona)},
          {"mean_ratio", round4(s.meanRatio)},
          {"ratio_of_means", round4(s.ratioOfMeans)}};
}

std::string fmt(double v, const char* f = "%.3f") {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else if (c == '&')
      o += "&amp;";
    else if (c == '"')
      o += "&quot;";
    else
      o += c;
  }
  return o;
}

std::string statsCells(const EvaluationStats& s) {
  return "<td>" + std::to_string(s.frames) + "</td><td>" + fmt(100 * s.accuracy(), "%.1f") +
         " %</td><td>" + std::to_string(s.paired) + "</td><td>" + fmt(s.meanUser) + "</td><td>" +
         fmt(s.meanPersona) + "</td><td><b>" + fmt(s.meanRatio) + "</b></td><td>" +
         fmt(s.ratioOfMeans) + "</td>";
}

// The example's three masks over each other: front (x right, y up) and side (z towards the
// viewer to the right, y up) views on one scale, K_A green, K_U red, K_P blue, each K_P vertex
// joined to its K_A vertex.
std::string exampleSvg(const EvaluationExample& ex) {
  const double size = 120, gap = 16, pad = 8;
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (const Points3* m : {&ex.actor, &ex.user, &ex.persona})
    for (const auto& p : *m)
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], p[a]);
        hi[a] = std::max(hi[a], p[a]);
      }
  const double span = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1.0});
  const double scale = (size - 2 * pad) / span;
  // View 0: x → right; view 1: z → right. y up in both, centred in its square.
  auto x = [&](const Point3& p, int view) {
    const int a = view ? 2 : 0;
    return view * (size + gap) + size / 2 + (p[a] - (lo[a] + hi[a]) / 2) * scale;
  };
  auto y = [&](const Point3& p) { return size / 2 - (p[1] - (lo[1] + hi[1]) / 2) * scale; };
  std::string s = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" +
                  fmt(2 * size + gap, "%.0f") + "\" height=\"" + fmt(size, "%.0f") + "\">";
  for (int view = 0; view < 2; ++view) {
    s += "<rect x=\"" + fmt(view * (size + gap), "%.0f") + "\" y=\"0\" width=\"" +
         fmt(size, "%.0f") + "\" height=\"" + fmt(size, "%.0f") +
         "\" fill=\"none\" stroke=\"#ddd\"/>";
    for (std::size_t i = 0; i < ex.persona.size() && i < ex.actor.size(); ++i)
      s += "<line x1=\"" + fmt(x(ex.persona[i], view), "%.1f") + "\" y1=\"" +
           fmt(y(ex.persona[i]), "%.1f") + "\" x2=\"" + fmt(x(ex.actor[i], view), "%.1f") +
           "\" y2=\"" + fmt(y(ex.actor[i]), "%.1f") + "\" stroke=\"#9ab\" stroke-width=\"0.7\"/>";
    const std::pair<const Points3*, const char*> masks[] = {
        {&ex.user, "#c33"}, {&ex.actor, "#2a2"}, {&ex.persona, "#36c"}};
    for (const auto& [m, colour] : masks)
      for (const auto& p : *m)
        s += "<circle cx=\"" + fmt(x(p, view), "%.1f") + "\" cy=\"" + fmt(y(p), "%.1f") +
             "\" r=\"1.8\" fill=\"" + colour + "\"/>";
  }
  return s + "</svg>";
}

}  // namespace

bool EvaluationResult::goalMet() const {
  if (overall.paired == 0 || overall.meanRatio > 0.5) return false;
  for (const auto& c : classes)
    if (c.stats.paired >= kMinClassFrames && c.stats.meanRatio >= 1.0) return false;
  return true;
}

int classSwitches(const DriveResult& r, std::size_t component) {
  int switches = 0;
  std::string last;
  for (const auto& f : r.frames) {
    if (!f.tracked) continue;
    const DrivenComponent& dc = f.components.at(component);
    if (!dc.matched()) continue;
    if (!last.empty() && last != dc.matchedClass) ++switches;
    last = dc.matchedClass;
  }
  return switches;
}

EvaluationResult evaluate(const DriveResult& drive, const FaceShape& actorShape,
                          const PerformanceTruth& userTruth, const PerformanceTruth& actorTruth,
                          ClassMapping mapping) {
  checkSameScript(actorTruth, userTruth);
  if (drive.frames.size() != userTruth.frames.size())
    throw FormatError("the user's track " + drive.trackPath + " has " +
                          std::to_string(drive.frames.size()) + " frames, its truth file " +
                          std::to_string(userTruth.frames.size()) + " (not the same performance)",
                      userTruth.file, -1, "frame_count");
  EvaluationResult r;
  r.userTruth = userTruth.file;
  r.actorTruth = actorTruth.file;
  r.userSubject = userTruth.subject;
  r.actorSubject = actorTruth.subject;
  r.registration = drive.registration;
  r.actorShape = actorShape;
  r.userShape = drive.userShape;
  r.frames = static_cast<int>(drive.frames.size());
  r.keyframes = drive.keyframeCount();

  std::vector<const Component*> table;
  std::vector<std::vector<int>> vertices;
  for (const std::string& name : drive.components) {
    const Component* c = findComponent(name);
    if (!c) throw InvalidArgument("drive result names an unknown component '" + name + "'");
    table.push_back(c);
    vertices.push_back(componentVertices(*c));
  }
  std::map<std::pair<std::size_t, std::string>, Accumulator> perClass;
  std::map<std::pair<std::size_t, std::string>, std::vector<EvaluationExample>> examples;
  std::vector<Accumulator> perComponent(table.size());
  std::vector<int> trackedPerComponent(table.size(), 0);
  Accumulator all;
  for (std::size_t i = 0; i < drive.frames.size(); ++i) {
    const DrivenFrame& f = drive.frames[i];
    if (!f.tracked) continue;
    ++r.tracked;
    // Frame indices come from the track: the truth frame is the one of that index.
    if (f.index < 0 || f.index >= static_cast<int>(userTruth.frames.size()))
      throw FormatError("frame " + std::to_string(f.index) +
                            " of the user's track is not in "
                            "the truth file",
                        userTruth.file, -1, "frames");
    const auto& ut = userTruth.frames[static_cast<std::size_t>(f.index)];
    const auto& at = actorTruth.frames[static_cast<std::size_t>(f.index)];
    for (std::size_t k = 0; k < table.size(); ++k) {
      const DrivenComponent& dc = f.components.at(k);
      ++trackedPerComponent[k];
      EvaluatedComponent e;
      e.frame = f.index;
      e.time = f.time;
      e.component = table[k]->name;
      e.truthClass = componentLabel(*table[k], ut.className, mapping);
      e.userClass = dc.label;
      if (e.truthClass.empty()) continue;  // an event of AUs only: no class to compare with
      const std::string c1 = principal(dc.label);
      e.correct = !c1.empty() && c1 == e.truthClass;
      e.lenient = !c1.empty() && acceptedConfusion(e.truthClass, c1);
      e.matched = dc.matched() && !dc.userMask.empty();
      if (e.matched) {
        EvaluationExample ex{f.index, 0.0, select(at.mask, vertices[k]),
                             select(dc.userMask, vertices[k]), select(dc.mask, vertices[k])};
        e.mhdUser = modifiedHausdorff(ex.user, ex.actor);
        e.mhdPersona = modifiedHausdorff(ex.persona, ex.actor);
        e.hasRatio = e.mhdUser > 0.0;
        if (e.hasRatio) {
          e.ratio = e.mhdPersona / e.mhdUser;
          ex.ratio = e.ratio;
          examples[{k, e.truthClass}].push_back(std::move(ex));
        }
      }
      perClass[{k, e.truthClass}].add(e);
      perComponent[k].add(e);
      all.add(e);
      r.rows.push_back(std::move(e));
    }
  }
  for (const auto& [key, acc] : perClass) {
    EvaluationExample example;
    if (auto it = examples.find(key); it != examples.end()) {
      auto& v = it->second;  // in frame order
      std::stable_sort(
          v.begin(), v.end(),
          [](const EvaluationExample& a, const EvaluationExample& b) { return a.ratio < b.ratio; });
      example = std::move(v[(v.size() - 1) / 2]);
    }
    r.classes.push_back({table[key.first]->name, key.second, acc.finish(), std::move(example)});
  }
  for (std::size_t k = 0; k < table.size(); ++k) {
    EvaluationComponent c;
    c.component = table[k]->name;
    c.stats = perComponent[k].finish();
    c.tracked = trackedPerComponent[k];
    c.switches = classSwitches(drive, k);
    r.classSwitches += c.switches;
    r.components.push_back(std::move(c));
  }
  r.overall = all.finish();
  return r;
}

std::string evaluationJson(const EvaluationResult& r) {
  json classes = json::array();
  for (const auto& c : r.classes) {
    json j = statsJson(c.stats);
    j["component"] = c.component;
    j["class"] = c.label;
    if (c.example.frame >= 0) j["example_frame"] = c.example.frame;
    classes.push_back(j);
  }
  json comps = json::array();
  for (const auto& c : r.components) {
    json j = statsJson(c.stats);
    j["component"] = c.component;
    j["tracked"] = c.tracked;
    j["coverage"] = round4(c.coverage());
    j["switches"] = c.switches;
    comps.push_back(j);
  }
  json rows = json::array();
  for (const auto& e : r.rows) {
    json j = {{"frame", e.frame},      {"time", round4(e.time)}, {"component", e.component},
              {"truth", e.truthClass}, {"user", e.userClass},    {"correct", e.correct},
              {"matched", e.matched}};
    if (e.matched) {
      j["mhd_user"] = round4(e.mhdUser);
      j["mhd_persona"] = round4(e.mhdPersona);
    }
    if (e.hasRatio) j["ratio"] = round4(e.ratio);
    rows.push_back(j);
  }
  const json j = {{"format", "persona-evaluation"},
                  {"version", 1},
                  {"user_truth", r.userTruth},
                  {"actor_truth", r.actorTruth},
                  {"user_subject", r.userSubject},
                  {"actor_subject", r.actorSubject},
                  {"frames", r.frames},
                  {"tracked", r.tracked},
                  {"keyframes", r.keyframes},
                  {"keyframe_coverage", round4(r.keyframeCoverage())},
                  {"class_switches", r.classSwitches},
                  {"registration", toString(r.registration)},
                  {"actor_shape", json::parse(shapeSummaryJson(r.actorShape))},
                  {"user_shape", json::parse(shapeSummaryJson(r.userShape))},
                  {"headline", "mean_ratio"},
                  {"overall", statsJson(r.overall)},
                  {"goal",
                   {{"overall_mean_ratio_at_most", 0.5},
                    {"class_mean_ratio_below", 1.0},
                    {"class_min_paired", EvaluationResult::kMinClassFrames},
                    {"met", r.goalMet()}}},
                  {"components", comps},
                  {"classes", classes},
                  {"rows", rows}};
  return detail::dumpJson(j) + "\n";
}

std::string evaluationHtml(const EvaluationResult& r) {
  const std::string head =
      "<tr><th>frames</th><th>accuracy</th><th>paired</th><th>MHD(K_U,K_A) mm</th>"
      "<th>MHD(K_P,K_A) mm</th><th>mean ratio</th><th>ratio of means</th></tr>";
  std::string h =
      "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>Persona evaluation</title>"
      "<style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse;margin:1em 0}"
      "td,th{border:1px solid #bbb;padding:2px 8px;text-align:right}th{background:#eee}"
      "td:first-child,th:first-child{text-align:left}</style></head><body>\n";
  h += "<h1>Persona evaluation</h1>\n<p>Actor truth " + escape(r.actorTruth) + " (subject " +
       std::to_string(r.actorSubject) + "), user truth " + escape(r.userTruth) + " (subject " +
       std::to_string(r.userSubject) + "). " + std::to_string(r.frames) + " frames, " +
       std::to_string(r.tracked) + " tracked, " + std::to_string(r.keyframes) +
       " keyframes (coverage " + fmt(100 * r.keyframeCoverage(), "%.1f") + " %), " +
       std::to_string(r.classSwitches) + " class switches. Registration " +
       std::string(toString(r.registration)) +
       "; the actor's neutral depth: " + escape(describeShape(r.actorShape)) +
       "; the user's: " + escape(describeShape(r.userShape)) +
       ".</p>\n<p>Headline: the mean of the per-frame ratios "
       "MHD(K_P,K_A)/MHD(K_U,K_A) (symmetric modified Hausdorff distance, 3D, on each "
       "component's vertices) = <b>" +
       fmt(r.overall.meanRatio) + "</b> overall; goal (&le; 0.5 overall, &lt; 1 per class with " +
       "&ge; " + std::to_string(EvaluationResult::kMinClassFrames) + " paired frames) " +
       (r.goalMet() ? "met" : "not met") + ".</p>\n";
  h += "<h2>Overall and per component</h2>\n<table><tr><th>component</th>" + head.substr(4) +
       "\n<tr><td>all</td>" + statsCells(r.overall) + "</tr>\n";
  for (const auto& c : r.components)
    h += "<tr><td>" + escape(c.component) + " (coverage " + fmt(100 * c.coverage(), "%.1f") +
         " %, " + std::to_string(c.switches) + " switches)</td>" + statsCells(c.stats) + "</tr>\n";
  h += "</table>\n";
  std::string current;
  for (const auto& c : r.classes) {
    if (c.component != current) {
      if (!current.empty()) h += "</table>\n";
      current = c.component;
      h += "<h2>" + escape(current) + ": per truth class</h2>\n<table><tr><th>class</th>" +
           head.substr(4, head.size() - 9) +
           "<th>the frame of median ratio: front and side views of K_A (green), K_U (red), "
           "K_P (blue)</th></tr>\n";
    }
    h += "<tr><td>" + escape(c.label) + "</td>" + statsCells(c.stats) + "<td>" +
         (c.example.frame >= 0 ? "frame " + std::to_string(c.example.frame) + ", ratio " +
                                     fmt(c.example.ratio) + "<br>" + exampleSvg(c.example)
                               : std::string("no paired frame")) +
         "</td></tr>\n";
  }
  if (!current.empty()) h += "</table>\n";

  // Plot: per frame, both MHDs averaged over the components paired at that frame.
  std::map<int, std::pair<double, double>> sum;
  std::map<int, int> count;
  double maxV = 0.0;
  for (const auto& e : r.rows) {
    if (!e.hasRatio) continue;
    sum[e.frame].first += e.mhdUser;
    sum[e.frame].second += e.mhdPersona;
    ++count[e.frame];
  }
  for (const auto& [f, s] : sum) maxV = std::max({maxV, s.first / count[f], s.second / count[f]});
  const double w = 900, hgt = 300, left = 50, bottom = 30;
  const double frames = std::max(1, r.frames - 1);
  const double top = maxV > 0 ? maxV * 1.05 : 1.0;
  auto px = [&](int f) { return fmt(left + (w - left - 10) * f / frames, "%.1f"); };
  auto py = [&](double v) { return fmt(hgt - bottom - (hgt - bottom - 10) * v / top, "%.1f"); };
  std::string user, persona;
  for (const auto& [f, s] : sum) {
    user += px(f) + "," + py(s.first / count[f]) + " ";
    persona += px(f) + "," + py(s.second / count[f]) + " ";
  }
  h += "<h2>MHD over time (mean over the paired components of each frame)</h2>\n<svg "
       "xmlns=\"http://www.w3.org/2000/svg\" width=\"" +
       fmt(w, "%.0f") + "\" height=\"" + fmt(hgt, "%.0f") + "\">\n";
  h += "<line x1=\"" + fmt(left, "%.0f") + "\" y1=\"" + py(0) + "\" x2=\"" + px(r.frames - 1) +
       "\" y2=\"" + py(0) + "\" stroke=\"#000\"/><line x1=\"" + fmt(left, "%.0f") + "\" y1=\"" +
       py(0) + "\" x2=\"" + fmt(left, "%.0f") + "\" y2=\"" + py(top) + "\" stroke=\"#000\"/>\n";
  h += "<text x=\"4\" y=\"" + py(top) + "\" font-size=\"11\" dy=\"10\">" + fmt(top, "%.2f") +
       " mm</text><text x=\"4\" y=\"" + py(0) + "\" font-size=\"11\">0</text>\n";
  h += "<text x=\"" + px(r.frames - 1) + "\" y=\"" + fmt(hgt - 5, "%.0f") +
       "\" font-size=\"11\" text-anchor=\"end\">frame " + std::to_string(r.frames - 1) +
       "</text>\n";
  h += "<polyline fill=\"none\" stroke=\"#c33\" stroke-width=\"1\" points=\"" + user + "\"/>\n";
  h += "<polyline fill=\"none\" stroke=\"#36c\" stroke-width=\"1\" points=\"" + persona + "\"/>\n";
  h += "<text x=\"" + fmt(left + 10, "%.0f") +
       "\" y=\"14\" font-size=\"12\" fill=\"#c33\">MHD(K_U, K_A) user</text><text x=\"" +
       fmt(left + 200, "%.0f") +
       "\" y=\"14\" font-size=\"12\" fill=\"#36c\">MHD(K_P, K_A) Persona</text>\n</svg>\n";
  h += "</body></html>\n";
  return h;
}

void writeEvaluation(const std::filesystem::path& dir, const EvaluationResult& r) {
  ensureDirectory(dir);
  writeFileAtomic(dir / "evaluation.json", evaluationJson(r));
  writeFileAtomic(dir / "evaluation.html", evaluationHtml(r));
}

}  // namespace persona
