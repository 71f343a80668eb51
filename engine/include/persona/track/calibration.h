#pragma once
// Tracker calibration: a linear map that takes a tracker's 68 points into the landmark
// convention of a scan database, fitted where both are known (the synthetic generator's
// photos, whose true points each scan's .truth.json holds, and tracked renders of its
// performances, whose truth files hold each frame's). A tracker's error on such photos
// is mostly a bias that every face shares (face-api puts the outer brow ends outside the
// brows, the jaw low, ...): what the map removes.
//
// The map works in a face frame: the tracked points are aligned by a similarity
// (geometry/procrustes.h) on points 17-67 (all but the jaw line) onto the reference shape, the
// generator's mean face (ibug::meanFace) centred on those points and scaled to an
// outer-eye-corner distance of 1. There, with x the 136 coordinates of the aligned points,
//   calibrated(x) = x + (x - inputMean) * map + outputMean
// (a ridge regression of the residual truth - tracked on the whole shape), and the result is
// mapped back by the inverse similarity. The ridge weight is chosen by cross-validation over
// the database's subjects (folds of whole subjects, so a face is never both fitted and
// judged). docs/method.md departure 29; the file format ("persona-tracker-calibration",
// JSON) is in docs/formats.md.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "persona/core/landmarks.h"
#include "persona/track/track.h"

namespace persona {

// One photo or video frame: the tracker's points and the true ones, of one subject.
struct CalibrationSample {
  Points2 tracked;
  Points2 truth;
  int subject = 0;
};

// Point error of a set of photos: per photo the mean distance of the 68 points to the truth in
// % of the truth's outer-eye-corner distance, then median and 90th percentile over photos.
struct CalibrationError {
  double median = 0.0;
  double p90 = 0.0;
};

struct CalibrationOptions {
  // The ridge weights tried (per sample, in the face frame's units squared); the one with the
  // lowest cross-validated median error is kept.
  std::vector<double> ridges = {1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1};
  int folds = 4;  // subject folds of the cross-validation (fewer when there are fewer subjects)
  // InvalidArgument naming the option.
  void check() const;
};

struct TrackerCalibration {
  static constexpr int kFormatVersion = 1;
  static constexpr int kDims = 2 * ibug::kCount;
  std::string tracker;         // the tracker's name, as tracks record it ("faceapi")
  std::string trackerVersion;  // informative ("face-api 1.7.15")
  std::string source;          // what it was fitted on (a database folder; informative)
  int samples = 0;
  int subjects = 0;
  double ridge = 0.0;  // the ridge weight chosen
  Points2 reference;   // 68 points, the face frame
  Eigen::VectorXd inputMean = Eigen::VectorXd::Zero(kDims);
  Eigen::VectorXd outputMean = Eigen::VectorXd::Zero(kDims);
  Eigen::MatrixXd map = Eigen::MatrixXd::Zero(kDims, kDims);
  // Over the fitting samples: the tracker's own error, and the calibrated error of each sample
  // predicted by the map fitted without its subject (the cross-validation at `ridge`).
  CalibrationError before;
  CalibrationError heldOut;
  // Where it was read from, for errors (readCalibration sets it; not written).
  std::string file;

  // "fnv1a64:" and 16 hex digits of the serialised calibration: what a calibrated track
  // records, so that a track is never calibrated twice.
  std::string identity() const;
};

// Point error (CalibrationError) of tracked against true points, pairwise.
CalibrationError pointError(const std::vector<Points2>& tracked, const std::vector<Points2>& truth);

// Fits the map. The caller names what it was fitted for and on (tracker, trackerVersion,
// source): a calibration without a tracker is not written. DataError when there are fewer than
// 20 samples or fewer than 2 subjects, or a sample's points are not 68 finite points;
// InvalidArgument for bad options.
TrackerCalibration fitTrackerCalibration(const std::vector<CalibrationSample>& samples,
                                         const CalibrationOptions& options = {});

// The points through the calibration (68 finite points; InvalidArgument otherwise).
Points2 calibratePoints(const TrackerCalibration& c, const Points2& tracked);

// FormatError naming c.file (field "tracker") unless the calibration was fitted for `tracker`
// ("was fitted for tracker 'faceapi', these points are human's").
void requireCalibrationFor(const TrackerCalibration& c, const std::string& tracker);

// Every tracked frame's 68 points through the calibration, the track marked with the
// calibration's identity (Track::calibration). The tracker's dense mesh and its head pose are
// left as they are. FormatError naming c.file when the track was made by another tracker than
// the calibration's, or is calibrated already.
Track calibrateTrack(const Track& track, const TrackerCalibration& c);

// Checks a calibration's shapes and numbers: FormatError naming `file` and the field.
void validateCalibration(const TrackerCalibration& c, const std::string& file);
std::string serializeCalibration(const TrackerCalibration& c);
TrackerCalibration parseCalibration(const std::string& text, const std::string& file);
TrackerCalibration readCalibration(const std::filesystem::path& path);
// Atomic (core/files.h).
void writeCalibration(const std::filesystem::path& path, const TrackerCalibration& c);

}  // namespace persona
