#pragma once
// Classifying a whole landmark track (`persona classify-track`): per face a neutral
// (neutral.h), per frame the registration (2D, or 3D by head pose), and per component the
// class, its kind, the scores, the pose and the neutral used. Written as JSON (format
// "persona-classification", README.md "Real video: pose, neutral, classify-track") and CSV.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "persona/core/progress.h"
#include "persona/learn/model.h"
#include "persona/persona/neutral.h"
#include "persona/prep/scan_result.h"
#include "persona/track/overlay.h"
#include "persona/track/track.h"

namespace persona {

struct ClassifyTrackOptions {
  int face = -1;  // -1: every face of the track
  NeutralChoice neutral = NeutralChoice::parse("auto");
  double neutralMaxSpread = 5.0;
  AutoNeutralOptions autoNeutral;
  Registration registration = Registration::Pose3D;
  void check() const;
};

struct ClassifiedComponent {
  Interpretation interpretation;
  std::vector<double> scores;  // φ per class of the model's component
};

struct ClassifiedFrame {
  int index = 0;
  double time = 0.0;
  bool tracked = false;
  std::optional<HeadRotation> pose;             // Pose3D: the pose the frame was registered with
  bool poseEstimated = false;                   // estimated on the pose points (the track had none)
  std::vector<ClassifiedComponent> components;  // the model's components, in order (tracked)
  Points2 registered;  // the 68 points in the mask frame, as classified (tracked frames)
};

struct ClassifiedFace {
  int id = 0;
  std::string label;
  NeutralEstimate neutral;
  std::vector<ClassifiedFrame> frames;  // every frame of the face
};

struct TrackClassification {
  std::string modelIdentity, modelPath, trackPath, video;
  Registration registration = Registration::Pose3D;
  std::vector<std::string> components;            // the model's, in order
  std::vector<std::vector<std::string>> classes;  // per component
  std::vector<ClassifiedFace> faces;
  std::vector<std::string> warnings;  // neutral warnings, one line each, naming the face
};

// InvalidArgument for a face that is not in the track or an unusable neutral frame;
// DataError for a frame that cannot be registered. Cancelled when asked to stop.
TrackClassification classifyTrack(const FrameClassifier& classifier, const Track& track,
                                  const ClassifyTrackOptions& options,
                                  const Progress& progress = {});

// JSON text (format "persona-classification", version 1) and CSV (one row per face and frame).
std::string serializeClassification(const TrackClassification& c);
std::string classificationCsv(const TrackClassification& c);

// What `persona overlay --classes FILE` draws under each face: per (face id, frame) the line
// "mouth <class>" and "brows <right> | <left>" ("?c1" for an unknown component), read from a
// classification file. FormatError / VersionError naming the file and field.
OverlayCaptions readClassificationCaptions(const std::filesystem::path& file);

// What a class means for the judgement of real video (README "Judging on labelled frames"):
// the mouth is open when the class's action units include 25, 26 or 27; the brows are raised
// for AU 1 or 2; the eyes closed for AU 43. "N", "c1" or "c1/c2" (c1 decides); false for
// classes outside the table.
bool classOpensMouth(const std::string& label);

// The classes whose scans show the lips apart (FACS scores AU 25 whenever the lips part,
// whatever parts them): a class's median inner-lip gap (61–67, 62–66, 63–65 on the photo's
// points, in % of their eye-corner distance 36–45) over its accepted scans is above the
// largest of the neutral (N) scans'. Measured on the scans a model was trained on, it says
// which classes the model learned as open mouths (e.g. the generator's LFAU_10, LFAU_16,
// E_DISGUST), without any labelled video. Classes of the class table only; sorted; empty
// without neutral scans.
std::vector<std::string> classesWithLipsApart(const std::vector<ScanResult>& scans);
bool classRaisesBrows(const std::string& label);
bool classClosesEyes(const std::string& label);

// ------------------------------------------------------------------ judging on labelled frames
// Frames of a video labelled by a person (tests/data/megamind/labels.csv: frame, face, mouth
// open|closed, brows raised|not_raised, eyes open|closed, split tune|test; an empty cell is
// undecided). FormatError naming the file and line for a malformed row.
struct FrameLabel {
  int frame = 0, face = 0;
  std::string mouth, brows, eyes, split;
};
std::vector<FrameLabel> readFrameLabels(const std::filesystem::path& csv);

// Agreement of one attribute ("mouth": open, "brows": raised, "eyes": closed) on one split.
struct Agreement {
  std::string attribute, split;
  int frames = 0;          // labelled (decided) and tracked
  int classifier = 0;      // frames where classify-track's call agrees with the label
  int baseline = 0;        // where the geometric baseline agrees
  int constant = 0;        // where the tune split's majority label agrees
  int unknown = 0;         // frames whose deciding component(s) were unknown (c1 still decides)
  double threshold = 0.0;  // the baseline's threshold, fitted on the tune split
  std::string majority;    // the constant guess
};

struct Judgement {
  std::vector<Agreement> rows;  // per attribute: tune, then test
  int untracked = 0;            // labelled frames the track has no points for (left out)
};

// The classifier's call (c1 of the component decides, also when unknown; README "Judging on
// labelled frames"): mouth open when classOpensMouth(mouth c1); brows raised when either
// brow's c1 raises them; eyes closed when either eye's c1 closes them. The geometric baseline
// from the same registered points and neutral, in % of the neutral's eye-corner distance:
// mouth the inner-lip gap (61–67, 62–66, 63–65) minus the neutral's; brows the mean height of
// 17–26 above the mean of the eye points 36–47, minus the neutral's; eyes the lid closing
// (neutral's minus the frame's mean of 37–41, 38–40, 43–47, 44–46). Each is thresholded at the
// value that agrees best with the tune split among the midpoints between consecutive tune
// values, one unit below the lowest (every frame called) and one above the highest (ties: the
// lowest).
// 'openClasses' (classesWithLipsApart) also count as mouth open.
Judgement judgeClassification(const TrackClassification& c, const std::vector<FrameLabel>& labels,
                              const std::vector<std::string>& openClasses = {});

}  // namespace persona
