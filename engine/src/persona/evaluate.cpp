#include "persona/persona/evaluate.h"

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

EvaluationResult evaluate(const DriveResult& drive, const PerformanceTruth& userTruth,
                          const PerformanceTruth& actorTruth, ClassMapping mapping) {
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
        const Points3 ka = select(at.mask, vertices[k]);
        e.mhdUser = modifiedHausdorff(select(dc.userMask, vertices[k]), ka);
        e.mhdPersona = modifiedHausdorff(select(dc.mask, vertices[k]), ka);
        e.hasRatio = e.mhdUser > 0.0;
        if (e.hasRatio) e.ratio = e.mhdPersona / e.mhdUser;
      }
      perClass[{k, e.truthClass}].add(e);
      perComponent[k].add(e);
      all.add(e);
      r.rows.push_back(std::move(e));
    }
  }
  for (const auto& [key, acc] : perClass)
    r.classes.push_back({table[key.first]->name, key.second, acc.finish()});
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
       std::to_string(r.classSwitches) +
       " class switches.</p>\n<p>Headline: the mean of the per-frame ratios "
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
           head.substr(4) + "\n";
    }
    h += "<tr><td>" + escape(c.label) + "</td>" + statsCells(c.stats) + "</tr>\n";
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
