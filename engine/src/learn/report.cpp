// The evaluation report of `persona train`: JSON, and an HTML page with inline SVG plots.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "augment_json.h"
#include "core/json_fields.h"
#include "persona/core/files.h"
#include "persona/learn/training.h"

namespace persona {

using nlohmann::json;

namespace {
// How the model was trained, as report.json records it: "thresholds", "augment" (with
// augmented copies), "mouth_nose". What trainingSettings() reads, for this run and others.
json trainingFields(const Model& m) {
  json f = {{"thresholds",
             {{"l1", m.thresholds.l1},
              {"l2", m.thresholds.l2},
              {"emotion_agreement", m.thresholds.emotionAgreement}}},
            {"mouth_nose",
             std::any_of(m.components.begin(), m.components.end(),
                         [](const ComponentModel& c) { return !c.contextPoints.empty(); })}};
  if (m.provenance.augment.copies > 0) f["augment"] = detail::augmentJson(m.provenance.augment);
  return f;
}

// What a run's report.json says of how it was trained, in one line for the comparison table:
// "augment 4 (rotation 4°, noise 0.0042, lip closure 0.5), mouth with nose base, emotion
// agreement 1"; reports written before a field existed leave it out.
std::string trainingSettings(const json& report) {
  auto num = [](double v) {
    std::ostringstream o;
    o << v;
    return o.str();
  };
  std::string s;
  const json* a = report.contains("augment") ? &report["augment"] : nullptr;
  if (a && a->is_object() && a->value("copies", 0) > 0) {
    s = "augment " + std::to_string(a->value("copies", 0)) + " (rotation " +
        num(a->value("rotation", 0.0)) + "°, noise " + num(a->value("noise", 0.0));
    if (a->value("lip_closure", 0.0) > 0) s += ", lip closure " + num(a->value("lip_closure", 0.0));
    s += ")";
  } else {
    s = "no augmentation";
  }
  if (report.value("mouth_nose", false)) s += ", mouth with nose base";
  const json& t = report.contains("thresholds") ? report["thresholds"] : json();
  if (t.is_object() && t.contains("emotion_agreement") && t["emotion_agreement"].is_number())
    s += ", emotion agreement " + num(t["emotion_agreement"].get<double>());
  return s;
}
}  // namespace

std::string reportJson(const TrainReport& r, const Model& m) {
  json comps = json::array();
  for (const auto& c : r.components) {
    comps.push_back(
        {{"component", c.component},
         {"classes", c.classes},
         {"pca_dimensions", c.pcaDimensions},
         {"thesis_pca_dimensions", c.thesisPcaDimensions},
         {"cumulative_variance", c.cumulativeVariance},
         {"training_samples", c.trainingSamples},
         {"validation_samples", c.validationSamples},
         {"test_samples", c.testSamples},
         {"training_accuracy", c.trainingAccuracy},
         {"validation_accuracy", c.validationAccuracy},
         {"restart_accuracies", c.restartAccuracies},
         {"chosen_restart", c.chosenRestart},
         {"epochs", c.epochs},
         // null: no held-out scans, no figure (not 0 %)
         {"accuracy", c.evaluated() ? json(c.accuracy) : json()},
         {"accepted_accuracy", c.evaluated() ? json(c.acceptedAccuracy) : json()},
         {"unknown_rate", c.evaluated() ? json(c.unknownRate) : json()},
         {"composite_rate", c.evaluated() ? json(c.compositeRate) : json()},
         {"uncalibrated_unknown_rate", c.evaluated() ? json(c.uncalibratedUnknownRate) : json()},
         {"uncalibrated_composite_rate",
          c.evaluated() ? json(c.uncalibratedCompositeRate) : json()},
         {"confusion", c.confusion},
         {"seconds", c.seconds}});
  }
  json accepted = json::array();
  for (const auto& [a, b] : acceptedConfusions()) accepted.push_back({a, b});
  const json j = {{"format", "persona-train-report"},
                  {"version", 1},
                  {"database", m.provenance.database},
                  {"classifier", m.provenance.classifier},
                  {"seed", m.provenance.seed},
                  {"restarts", m.provenance.restarts},
                  {"pca_variance", m.provenance.pcaVariance},
                  {"class_mapping", m.provenance.classMapping},
                  {"scans", r.scans},
                  {"train_subjects", r.trainSubjects},
                  {"validation_subjects", r.validationSubjects},
                  {"test_subjects", r.testSubjects},
                  {"accepted_confusions", accepted},
                  {"components", comps},
                  {"notes", r.notes},
                  {"seconds", r.seconds}};
  json out = j;
  out.update(trainingFields(m));
  out["label"] = r.label;
  json compared = json::array();
  for (const auto& c : r.compared)
    compared.push_back({{"label", c.label},
                        {"database", c.database},
                        {"settings", c.settings},
                        {"accuracy", c.accuracy},
                        {"unknown_rate", c.unknownRate}});
  out["compared"] = compared;
  return detail::dumpJson(out, 2) + "\n";
}

ComparedRun readComparedReport(const std::string& label, const std::string& file) {
  const json j = detail::parseJson(readTextFile(file, kMaxModelFileBytes), file);
  const detail::JsonFields rd{file};
  if (!j.is_object() || j.value("format", "") != "persona-train-report")
    throw FormatError("not a training report (format is not 'persona-train-report')", file);
  ComparedRun c;
  c.label = label;
  const json& db = rd.at(j, "database", "");
  if (db.is_string()) c.database = db.get<std::string>();
  c.settings = trainingSettings(j);
  const json& comps = rd.at(j, "components", "");
  if (!comps.is_array()) rd.fail("components", "not a list");
  for (std::size_t i = 0; i < comps.size(); ++i) {
    const std::string at = "components[" + std::to_string(i) + "].";
    const json& name = rd.at(comps[i], "component", at);
    if (!name.is_string()) rd.fail(at + "component", "not a string");
    if (rd.at(comps[i], "accuracy", at).is_null()) continue;  // no held-out figure in that run
    c.accuracy[name.get<std::string>()] =
        rd.number(rd.at(comps[i], "accuracy", at), at + "accuracy");
    c.unknownRate[name.get<std::string>()] =
        rd.number(rd.at(comps[i], "unknown_rate", at), at + "unknown_rate");
  }
  return c;
}

namespace {
std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '&':
        o += "&amp;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}
std::string num(double v, int digits = 1) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}
std::string pct(double v) { return num(100.0 * v) + " %"; }

// Cumulative explained variance of every component on one chart.
std::string varianceSvg(const TrainReport& r) {
  const double w = 560, h = 300, l = 50, b = 40, t = 15, rt = 130;
  std::size_t maxAxes = 1;
  for (const auto& c : r.components) maxAxes = std::max(maxAxes, c.cumulativeVariance.size());
  const char* colours[] = {"#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e"};
  std::ostringstream s;
  s << "<svg xmlns='http://www.w3.org/2000/svg' width='" << w << "' height='" << h
    << "' font-family='sans-serif' font-size='11'>";
  const double pw = w - l - rt, ph = h - t - b;
  auto X = [&](double k) { return l + (maxAxes > 1 ? (k - 1) / (maxAxes - 1) : 0.5) * pw; };
  auto Y = [&](double v) { return t + (1.0 - v) * ph; };
  for (double v = 0; v <= 1.0001; v += 0.25) {
    s << "<line x1='" << l << "' x2='" << l + pw << "' y1='" << Y(v) << "' y2='" << Y(v)
      << "' stroke='#ddd'/><text x='" << l - 5 << "' y='" << Y(v) + 4 << "' text-anchor='end'>"
      << num(100 * v, 0) << "%</text>";
  }
  for (std::size_t k = 1; k <= maxAxes; ++k)
    s << "<text x='" << X(k) << "' y='" << t + ph + 14 << "' text-anchor='middle'>" << k
      << "</text>";
  s << "<text x='" << l + pw / 2 << "' y='" << h - 5
    << "' text-anchor='middle'>principal components kept</text>";
  for (std::size_t i = 0; i < r.components.size(); ++i) {
    const auto& c = r.components[i];
    const char* col = colours[i % 5];
    s << "<polyline fill='none' stroke='" << col << "' stroke-width='2' points='";
    for (std::size_t k = 0; k < c.cumulativeVariance.size(); ++k)
      s << X(k + 1) << "," << Y(c.cumulativeVariance[k]) << " ";
    s << "'/>";
    if (c.pcaDimensions >= 1 && c.pcaDimensions <= static_cast<int>(c.cumulativeVariance.size()))
      s << "<circle cx='" << X(c.pcaDimensions) << "' cy='"
        << Y(c.cumulativeVariance[c.pcaDimensions - 1]) << "' r='4' fill='" << col << "'/>";
    s << "<rect x='" << l + pw + 10 << "' y='" << t + 16 * i << "' width='10' height='10' fill='"
      << col << "'/><text x='" << l + pw + 25 << "' y='" << t + 16 * i + 9 << "'>"
      << esc(c.component) << " (" << c.pcaDimensions << ")</text>";
  }
  s << "</svg>";
  return s.str();
}

// Strict and lenient held-out accuracy per component, with the acceptance levels.
std::string accuracySvg(const TrainReport& r) {
  const double w = 560, h = 260, l = 50, b = 40, t = 15;
  const double pw = w - l - 20, ph = h - t - b;
  std::ostringstream s;
  s << "<svg xmlns='http://www.w3.org/2000/svg' width='" << w << "' height='" << h
    << "' font-family='sans-serif' font-size='11'>";
  auto Y = [&](double v) { return t + (1.0 - v) * ph; };
  for (double v = 0; v <= 1.0001; v += 0.2)
    s << "<line x1='" << l << "' x2='" << l + pw << "' y1='" << Y(v) << "' y2='" << Y(v)
      << "' stroke='#ddd'/><text x='" << l - 5 << "' y='" << Y(v) + 4 << "' text-anchor='end'>"
      << num(100 * v, 0) << "%</text>";
  const double slot = pw / std::max<std::size_t>(r.components.size(), 1);
  for (std::size_t i = 0; i < r.components.size(); ++i) {
    const auto& c = r.components[i];
    const double x0 = l + slot * i + slot * 0.15, bw = slot * 0.33;
    if (!c.evaluated()) continue;  // no held-out figure to draw
    const double level = acceptanceLevel(c.component);
    s << "<rect x='" << x0 << "' y='" << Y(c.accuracy) << "' width='" << bw << "' height='"
      << Y(0) - Y(c.accuracy) << "' fill='#1f77b4'><title>strict " << pct(c.accuracy)
      << "</title></rect>";
    s << "<rect x='" << x0 + bw << "' y='" << Y(c.acceptedAccuracy) << "' width='" << bw
      << "' height='" << Y(0) - Y(c.acceptedAccuracy)
      << "' fill='#aec7e8'><title>accepted confusions " << pct(c.acceptedAccuracy)
      << "</title></rect>";
    s << "<line x1='" << x0 - 4 << "' x2='" << x0 + 2 * bw + 4 << "' y1='" << Y(level) << "' y2='"
      << Y(level) << "' stroke='#d62728' stroke-dasharray='4 2'/>";
    s << "<text x='" << x0 + bw << "' y='" << t + ph + 14 << "' text-anchor='middle'>"
      << esc(c.component) << "</text>";
  }
  s << "<text x='" << l << "' y='" << h - 5
    << "'>dark: strict; light: counting accepted confusions; dashed: thesis acceptance "
       "level</text>";
  s << "</svg>";
  return s.str();
}

std::string confusionTable(const ComponentEvaluation& c) {
  std::ostringstream s;
  s << "<table class='cm'><tr><th>truth \\ predicted</th>";
  for (const auto& k : c.classes) s << "<th class='v'><div>" << esc(k) << "</div></th>";
  s << "<th>recall</th></tr>";
  for (std::size_t i = 0; i < c.classes.size(); ++i) {
    int total = 0;
    for (int v : c.confusion[i]) total += v;
    s << "<tr><th>" << esc(c.classes[i]) << "</th>";
    for (std::size_t j = 0; j < c.classes.size(); ++j) {
      const int v = c.confusion[i][j];
      const double f = total ? static_cast<double>(v) / total : 0.0;
      const int shade = static_cast<int>(255 - 200 * f);
      const bool accepted = i != j && acceptedConfusion(c.classes[i], c.classes[j]);
      s << "<td style='background:rgb(" << shade << "," << shade << ",255)"
        << (accepted ? ";outline:2px solid #2ca02c" : "") << "'>" << (v ? std::to_string(v) : "")
        << "</td>";
    }
    s << "<td>" << (total ? pct(static_cast<double>(c.confusion[i][i]) / total) : "–")
      << "</td></tr>";
  }
  s << "</table>";
  return s.str();
}
}  // namespace

std::string reportHtml(const TrainReport& r, const Model& m) {
  std::ostringstream s;
  s << "<!DOCTYPE html><html><head><meta charset='utf-8'><title>Persona training report</title>"
       "<style>body{font-family:sans-serif;margin:2em;max-width:1200px}"
       "table{border-collapse:collapse;margin:0.5em 0}td,th{border:1px solid #ccc;padding:2px 5px;"
       "font-size:12px;text-align:right}table.cm th.v{height:90px;vertical-align:bottom}"
       "table.cm th.v div{writing-mode:vertical-rl;transform:rotate(180deg)}"
       ".bad{color:#d62728}.ok{color:#2ca02c}</style></head><body>";
  s << "<h1>Persona training report</h1>";
  s << "<p>Database <code>" << esc(m.provenance.database) << "</code>, " << r.scans << " scans of "
    << m.provenance.subjectCount << " subjects; classifier <b>" << esc(m.provenance.classifier)
    << "</b>, seed " << m.provenance.seed << ", " << m.provenance.restarts
    << " restarts, PCA variance target " << pct(m.provenance.pcaVariance) << ", class mapping "
    << esc(m.provenance.classMapping) << ", thresholds l1 = " << m.thresholds.l1
    << ", l2 = " << m.thresholds.l2 << ", emotion agreement " << m.thresholds.emotionAgreement
    << " (the held-out figures rate each component alone)"
    << "; software " << esc(m.provenance.softwareVersion)
    << ". Split by subject: " << r.trainSubjects.size() << " training, "
    << r.validationSubjects.size() << " validation (early stopping), " << r.testSubjects.size()
    << " held out for this evaluation. Training took " << num(r.seconds) << " s.</p>";
  s << "<h2>Held-out accuracy</h2><table><tr><th>component</th><th>classes</th><th>PCA dims "
       "(thesis)</th><th>variance kept</th><th>test scans</th><th>train acc.</th><th>validation "
       "acc.</th><th>held-out acc.</th><th>with accepted confusions</th><th>acceptance</th>"
       "<th>unknown</th><th>composite</th></tr>";
  for (const auto& c : r.components) {
    const double level = acceptanceLevel(c.component);
    const double kept = c.pcaDimensions >= 1 ? c.cumulativeVariance[c.pcaDimensions - 1] : 0.0;
    s << "<tr><th>" << esc(c.component) << "</th><td>" << c.classes.size() << "</td><td>"
      << c.pcaDimensions << " (" << c.thesisPcaDimensions << ")</td><td>" << pct(kept)
      << "</td><td>" << c.testSamples << "</td><td>" << pct(c.trainingAccuracy) << "</td><td>"
      << pct(c.validationAccuracy) << "</td>";
    if (c.evaluated())
      s << "<td class='" << (c.accuracy >= level ? "ok" : "bad") << "'>" << pct(c.accuracy)
        << "</td><td>" << pct(c.acceptedAccuracy) << "</td><td>≥ " << pct(level) << "</td><td>"
        << pct(c.unknownRate) << "</td><td>" << pct(c.compositeRate) << "</td></tr>";
    else
      s << "<td colspan='5'>no held-out scans: no held-out figure (≥ " << pct(level)
        << " not checked)</td></tr>";
  }
  s << "</table>" << accuracySvg(r);
  if (!r.compared.empty()) {
    // Side by side: the same held-out evaluation of runs on other training data.
    s << "<h2>Held-out accuracy by training data</h2><p>Each run trained and tested on its own "
         "work folder (generator truth, tracker points, tracker points with augmentation; "
         "README, \"Scan databases from a tracker\"). Unknown rate in brackets.</p>"
         "<table><tr><th>component</th>";
    for (const auto& c : r.compared) s << "<th>" << esc(c.label) << "</th>";
    s << "<th>" << esc(r.label.empty() ? "this run" : r.label) << "</th></tr>";
    for (const auto& c : r.components) {
      s << "<tr><th>" << esc(c.component) << "</th>";
      for (const auto& o : r.compared) {
        const auto a = o.accuracy.find(c.component);
        const auto u = o.unknownRate.find(c.component);
        s << "<td>" << (a == o.accuracy.end() ? std::string("–") : pct(a->second))
          << (u == o.unknownRate.end() ? std::string() : " (" + pct(u->second) + ")") << "</td>";
      }
      s << "<td>" << pct(c.accuracy) << " (" << pct(c.unknownRate) << ")</td></tr>";
    }
    s << "<tr><th>training</th>";
    for (const auto& o : r.compared) s << "<td>" << esc(o.settings) << "</td>";
    s << "<td>" << esc(trainingSettings(trainingFields(m))) << "</td></tr>";
    s << "</table><p>Work folders: ";
    for (const auto& o : r.compared)
      s << esc(o.label) << " <code>" << esc(o.database) << "</code>; ";
    s << esc(r.label.empty() ? "this run" : r.label) << " <code>" << esc(m.provenance.database)
      << "</code>.</p>";
  }
  s << "<h2>PCA: cumulative explained variance</h2>" << varianceSvg(r)
    << "<p>Dots mark the dimension kept.</p>";
  s << "<h2>Confusion matrices (held-out subjects)</h2><p>Rows: true class; columns: arg-max "
       "class. Green outlines: accepted confusions (";
  for (const auto& [a, b] : acceptedConfusions()) s << esc(a) << "/" << esc(b) << " ";
  s << ").</p>";
  for (const auto& c : r.components)
    s << "<h3>" << esc(c.component) << "</h3>" << confusionTable(c);
  if (!r.notes.empty()) {
    s << "<h2>Dropped data</h2><ul>";
    for (const auto& n : r.notes) s << "<li>" << esc(n) << "</li>";
    s << "</ul>";
  }
  s << "<h2>Subjects</h2><p>Held out: ";
  for (const auto& n : r.testSubjects) s << esc(n) << " ";
  s << "</p><p>Validation: ";
  for (const auto& n : r.validationSubjects) s << esc(n) << " ";
  s << "</p></body></html>\n";
  return s.str();
}

}  // namespace persona
