#include "persona/track/calibration.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "core/json_fields.h"
#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/core/text.h"
#include "persona/geometry/procrustes.h"

namespace persona {

using nlohmann::json;

namespace {
constexpr const char* kFormat = "persona-tracker-calibration";
constexpr int kAlignFirst = ibug::kRightBrowFirst;  // points 17-67: all but the jaw line
constexpr int kMinSamples = 20;

Points2 alignmentPoints(const Points2& p) { return Points2(p.begin() + kAlignFirst, p.end()); }

bool finite68(const Points2& p) {
  return p.size() == static_cast<std::size_t>(ibug::kCount) &&
         std::all_of(p.begin(), p.end(), [](const Point2& q) { return q.allFinite(); });
}

// The face frame: the generator's mean face in image orientation (y down), centred on the
// alignment points and scaled to an outer-eye-corner distance of 1.
Points2 referenceShape() {
  Points2 ref;
  for (const Point2& p : ibug::meanFace()) ref.push_back(flipImageY(p));
  Point2 centre = Point2::Zero();
  for (int i = kAlignFirst; i < ibug::kCount; ++i) centre += ref[static_cast<std::size_t>(i)];
  centre /= ibug::kCount - kAlignFirst;
  const double scale = 1.0 / ibug::outerEyeDistance(ref);
  for (Point2& p : ref) p = (p - centre) * scale;
  return ref;
}

Eigen::VectorXd flatten(const Points2& p, const Similarity2& t) {
  Eigen::VectorXd v(TrackerCalibration::kDims);
  for (std::size_t i = 0; i < p.size(); ++i)
    v.segment<2>(static_cast<Eigen::Index>(2 * i)) = t.apply(p[i]);
  return v;
}

// A sample in the face frame: x the tracked points, y the truth, both by the similarity that
// aligns the tracked points.
struct FrameSample {
  Eigen::VectorXd x, y;
  int subject = 0;
};

struct LinearMap {
  Eigen::VectorXd inputMean, outputMean;
  Eigen::MatrixXd map;
};

// The normal equations of a ridge regression of the residual on some samples: everything but
// the ridge weight, so that the weights tried share one pass over the samples.
struct NormalEquations {
  Eigen::VectorXd inputMean, outputMean;
  Eigen::MatrixXd gram, xr;  // Xᵀ X and Xᵀ R of the centred samples
  double count = 0;

  explicit NormalEquations(const std::vector<const FrameSample*>& s) {
    const auto n = static_cast<Eigen::Index>(s.size());
    constexpr int d = TrackerCalibration::kDims;
    Eigen::MatrixXd x(n, d), r(n, d);
    for (Eigen::Index i = 0; i < n; ++i) {
      x.row(i) = s[static_cast<std::size_t>(i)]->x.transpose();
      r.row(i) =
          (s[static_cast<std::size_t>(i)]->y - s[static_cast<std::size_t>(i)]->x).transpose();
    }
    inputMean = x.colwise().mean().transpose();
    outputMean = r.colwise().mean().transpose();
    x.rowwise() -= inputMean.transpose();
    r.rowwise() -= outputMean.transpose();
    gram = x.transpose() * x;
    xr = x.transpose() * r;
    count = static_cast<double>(n);
  }

  LinearMap solve(double ridge) const {
    Eigen::MatrixXd g = gram;
    g.diagonal().array() += ridge * count;
    return {inputMean, outputMean, g.ldlt().solve(xr)};
  }
};

// calibrated(x) = x + (x - inputMean) * map + outputMean, by reference: the map is 136 x 136
// and this runs once per tracked frame.
Eigen::VectorXd applyMap(const Eigen::VectorXd& inputMean, const Eigen::VectorXd& outputMean,
                         const Eigen::MatrixXd& map, const Eigen::VectorXd& x) {
  return x + map.transpose() * (x - inputMean) + outputMean;
}

// Per-sample error in % of the truth's outer-eye-corner distance, in the face frame.
double sampleError(const Eigen::VectorXd& p, const Eigen::VectorXd& truth) {
  double sum = 0;
  for (int i = 0; i < ibug::kCount; ++i)
    sum += (p.segment<2>(2 * i) - truth.segment<2>(2 * i)).norm();
  const double eyes =
      (truth.segment<2>(2 * ibug::kRightEyeOuter) - truth.segment<2>(2 * ibug::kLeftEyeOuter))
          .norm();
  return 100.0 * sum / ibug::kCount / eyes;
}

CalibrationError summarise(std::vector<double> e) {
  CalibrationError out;
  if (e.empty()) return out;
  std::sort(e.begin(), e.end());
  const auto at = [&](double q) {
    const double pos = q * static_cast<double>(e.size() - 1);
    const auto lo = static_cast<std::size_t>(std::floor(pos));
    const auto hi = std::min(lo + 1, e.size() - 1);
    return e[lo] + (pos - static_cast<double>(lo)) * (e[hi] - e[lo]);
  };
  out.median = at(0.5);
  out.p90 = at(0.9);
  return out;
}

Similarity2 frameFromPoints(const TrackerCalibration& c, const Points2& tracked) {
  return procrustes(alignmentPoints(tracked), alignmentPoints(c.reference)).to_from_from;
}

json errorJson(const CalibrationError& e) { return {{"median", e.median}, {"p90", e.p90}}; }
}  // namespace

void CalibrationOptions::check() const {
  PERSONA_CHECK_OPTION(
      ridges,
      !ridges.empty() && std::all_of(ridges.begin(), ridges.end(),
                                     [](double r) { return std::isfinite(r) && r > 0; }),
      "must be one or more positive numbers");
  PERSONA_CHECK_OPTION(folds, folds >= 2 && folds <= 100, "must be 2..100");
}

std::string TrackerCalibration::identity() const {
  return text::contentIdentity(serializeCalibration(*this));
}

CalibrationError pointError(const std::vector<Points2>& tracked,
                            const std::vector<Points2>& truth) {
  if (tracked.size() != truth.size())
    throw InvalidArgument("point error: " + std::to_string(tracked.size()) + " tracked and " +
                          std::to_string(truth.size()) + " true point sets");
  std::vector<double> e;
  const Similarity2 identity;
  for (std::size_t i = 0; i < tracked.size(); ++i) {
    if (!finite68(tracked[i]) || !finite68(truth[i]))
      throw InvalidArgument("point error: sample " + std::to_string(i) +
                            " does not have 68 finite points");
    e.push_back(sampleError(flatten(tracked[i], identity), flatten(truth[i], identity)));
  }
  return summarise(std::move(e));
}

TrackerCalibration fitTrackerCalibration(const std::vector<CalibrationSample>& samples,
                                         const CalibrationOptions& options) {
  options.check();
  TrackerCalibration c;
  c.reference = referenceShape();
  std::set<int> subjectSet;
  std::vector<FrameSample> frame;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const CalibrationSample& s = samples[i];
    if (!finite68(s.tracked) || !finite68(s.truth))
      throw DataError("calibration sample " + std::to_string(i) +
                      " does not have 68 finite tracked and true points");
    const Similarity2 t = frameFromPoints(c, s.tracked);
    frame.push_back({flatten(s.tracked, t), flatten(s.truth, t), s.subject});
    subjectSet.insert(s.subject);
  }
  if (static_cast<int>(frame.size()) < kMinSamples)
    throw DataError("a tracker calibration needs at least " + std::to_string(kMinSamples) +
                    " photos with tracked and true points, got " + std::to_string(frame.size()));
  if (subjectSet.size() < 2)
    throw DataError(
        "a tracker calibration needs photos of at least 2 subjects (its cross-validation holds "
        "whole subjects out), got " +
        std::to_string(subjectSet.size()));
  c.samples = static_cast<int>(frame.size());
  c.subjects = static_cast<int>(subjectSet.size());

  // Folds of whole subjects, in subject order: fold k holds every k-th subject.
  const std::vector<int> subjects(subjectSet.begin(), subjectSet.end());
  const int folds = std::min<int>(options.folds, static_cast<int>(subjects.size()));
  const auto foldOf = [&](int subject) {
    const auto at = std::lower_bound(subjects.begin(), subjects.end(), subject) - subjects.begin();
    return static_cast<int>(at % folds);
  };
  std::vector<double> before;
  for (const FrameSample& s : frame) before.push_back(sampleError(s.x, s.y));
  c.before = summarise(before);

  // Per fold, the normal equations once, then a held-out error per ridge weight.
  std::vector<std::vector<double>> held(options.ridges.size(), std::vector<double>(frame.size()));
  for (int k = 0; k < folds; ++k) {
    std::vector<const FrameSample*> fit;
    for (const FrameSample& s : frame)
      if (foldOf(s.subject) != k) fit.push_back(&s);
    const NormalEquations normal(fit);
    for (std::size_t r = 0; r < options.ridges.size(); ++r) {
      const LinearMap m = normal.solve(options.ridges[r]);
      for (std::size_t i = 0; i < frame.size(); ++i)
        if (foldOf(frame[i].subject) == k)
          held[r][i] =
              sampleError(applyMap(m.inputMean, m.outputMean, m.map, frame[i].x), frame[i].y);
    }
  }
  for (std::size_t r = 0; r < options.ridges.size(); ++r) {
    const CalibrationError e = summarise(held[r]);
    if (r == 0 || e.median < c.heldOut.median) {
      c.heldOut = e;
      c.ridge = options.ridges[r];
    }
  }
  std::vector<const FrameSample*> all;
  for (const FrameSample& s : frame) all.push_back(&s);
  const LinearMap m = NormalEquations(all).solve(c.ridge);
  c.inputMean = m.inputMean;
  c.outputMean = m.outputMean;
  c.map = m.map;
  return c;
}

Points2 calibratePoints(const TrackerCalibration& c, const Points2& tracked) {
  if (!finite68(tracked)) throw InvalidArgument("calibration: not 68 finite points");
  const Similarity2 t = frameFromPoints(c, tracked);
  const Eigen::VectorXd y = applyMap(c.inputMean, c.outputMean, c.map, flatten(tracked, t));
  const Similarity2 back = t.inverse();
  Points2 out;
  out.reserve(tracked.size());
  for (int i = 0; i < ibug::kCount; ++i) out.push_back(back.apply(y.segment<2>(2 * i)));
  return out;
}

void requireCalibrationFor(const TrackerCalibration& c, const std::string& tracker) {
  if (tracker != c.tracker)
    throw FormatError(
        "was fitted for tracker '" + c.tracker + "', these points are " + tracker + "'s",
        c.file.empty() ? "calibration" : c.file, -1, "tracker");
}

Track calibrateTrack(const Track& track, const TrackerCalibration& c) {
  if (!track.calibration.empty())
    throw FormatError("the track is calibrated already (" + track.calibration + ")",
                      c.file.empty() ? "calibration" : c.file);
  requireCalibrationFor(c, track.tracker);
  Track out = track;
  for (FaceTrack& face : out.faces)
    for (TrackFrame& f : face.frames)
      if (f.success) f.points = calibratePoints(c, f.points);
  out.calibration = c.identity();
  return out;
}

void validateCalibration(const TrackerCalibration& c, const std::string& file) {
  constexpr int d = TrackerCalibration::kDims;
  if (c.tracker.empty()) throw FormatError("is empty", file, -1, "tracker");
  if (!finite68(c.reference)) throw FormatError("expected 68 finite points", file, -1, "reference");
  // The alignment needs a reference with spread: two equal points would make it singular.
  if (!(ibug::outerEyeDistance(c.reference) > 0))
    throw FormatError("its outer eye corners coincide", file, -1, "reference");
  if (c.inputMean.size() != d || !c.inputMean.allFinite())
    throw FormatError("expected " + std::to_string(d) + " finite numbers", file, -1, "input_mean");
  if (c.outputMean.size() != d || !c.outputMean.allFinite())
    throw FormatError("expected " + std::to_string(d) + " finite numbers", file, -1, "output_mean");
  if (c.map.rows() != d || c.map.cols() != d || !c.map.allFinite())
    throw FormatError(
        "expected " + std::to_string(d) + " rows of " + std::to_string(d) + " finite numbers", file,
        -1, "map");
  if (!(c.ridge >= 0) || !std::isfinite(c.ridge))
    throw FormatError("must be a finite number >= 0", file, -1, "ridge");
}

std::string serializeCalibration(const TrackerCalibration& c) {
  const json j = {{"format", kFormat},
                  {"version", TrackerCalibration::kFormatVersion},
                  {"tracker", c.tracker},
                  {"tracker_version", c.trackerVersion},
                  {"source", c.source},
                  {"samples", c.samples},
                  {"subjects", c.subjects},
                  {"ridge", c.ridge},
                  {"error_before", errorJson(c.before)},
                  {"error_held_out", errorJson(c.heldOut)},
                  {"reference", detail::pointsJson(c.reference)},
                  {"input_mean", detail::vectorJson(c.inputMean)},
                  {"output_mean", detail::vectorJson(c.outputMean)},
                  {"map", detail::matrixJson(c.map)}};
  return detail::dumpJson(j) + "\n";
}

TrackerCalibration parseCalibration(const std::string& text, const std::string& file) {
  return detail::guardJson(file, [&] {
    const json j = detail::parseJson(text, file, "not valid JSON (corrupt or truncated?)");
    const detail::JsonFields rd{file};
    rd.formatVersion(j, kFormat, TrackerCalibration::kFormatVersion, "tracker calibration");
    constexpr int d = TrackerCalibration::kDims;
    TrackerCalibration c;
    c.tracker = rd.string(rd.at(j, "tracker", ""), "tracker");
    if (j.contains("tracker_version"))
      c.trackerVersion = rd.string(j["tracker_version"], "tracker_version");
    if (j.contains("source")) c.source = rd.string(j["source"], "source");
    c.samples = rd.integer(rd.at(j, "samples", ""), "samples", 0);
    c.subjects = rd.integer(rd.at(j, "subjects", ""), "subjects", 0);
    c.ridge = rd.number(rd.at(j, "ridge", ""), "ridge");
    for (auto [key, target] :
         {std::pair{"error_before", &c.before}, std::pair{"error_held_out", &c.heldOut}}) {
      const json& e = rd.at(j, key, "");
      target->median =
          rd.number(rd.at(e, "median", std::string(key) + "."), std::string(key) + ".median");
      target->p90 = rd.number(rd.at(e, "p90", std::string(key) + "."), std::string(key) + ".p90");
    }
    c.reference = rd.pointList<2, Points2>(rd.at(j, "reference", ""), "reference", ibug::kCount);
    c.inputMean = rd.vector(rd.at(j, "input_mean", ""), "input_mean", d);
    c.outputMean = rd.vector(rd.at(j, "output_mean", ""), "output_mean", d);
    c.map = rd.matrix(rd.at(j, "map", ""), "map", d);
    validateCalibration(c, file);
    return c;
  });
}

TrackerCalibration readCalibration(const std::filesystem::path& path) {
  TrackerCalibration c = parseCalibration(readTextFile(path, kMaxModelFileBytes), path.string());
  c.file = path.string();
  return c;
}

void writeCalibration(const std::filesystem::path& path, const TrackerCalibration& c) {
  validateCalibration(c, path.string());
  if (path.has_parent_path()) ensureDirectory(path.parent_path());
  writeFileAtomic(path, serializeCalibration(c));
}

}  // namespace persona
