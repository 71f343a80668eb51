#pragma once
// Synthetic performances: a subject of the synthetic FACS scan generator acting a script of
// expression classes and action units over time, for evaluating style transfer.
//
// The subject is the generator's (same seed and subject number: the same person as in
// `persona synth`'s database; a subject number beyond the training database's is a person
// held out of training), with its identity, per-AU strengths, motion style and asymmetry.
// Each script event is performed once, drawn the way the generator draws one scan of that
// class (per-performance variation, asymmetry jitter and, unless turned off, a little
// leakage of other AUs); over time it follows a smooth envelope from its onset to its apex,
// holds, and falls back from its offset to its end. Events that overlap add up.
//
// Per frame the performer gives the 68 iBUG image points (noise-free and as a tracker would
// report them), the active events with their weights, the AU intensities, and the subject's
// own 3D control mask: the standard mask's derivation rules on the noise-free 3D landmarks
// in the head frame, each derived vertex's depth on the deformed face, registered to the
// standard mask K0 on the six stable points the way `persona prep` registers scan masks.
// Two subjects performing the same script give paired frames: frame i is the same script
// position for both. Deterministic: the same script and options give the same bytes.
//
// The script file (format "persona-performance-script"), the truth file (format
// "persona-performance-truth") and the CLI are documented in README.md.
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "persona/core/image.h"
#include "persona/core/landmarks.h"
#include "persona/core/progress.h"
#include "persona/track/track.h"

namespace persona {

struct PerformanceEvent {
  std::string className;  // a class of the class table ("LFAU_12"), or "" for AUs only
  // Explicit action units: "AU12" (both sides), "AU12L" / "AU12R" (the subject's left or
  // right side) → intensity, added to the class's own AUs.
  std::map<std::string, double> actionUnits;
  std::string label;       // shown in the truth file; "" → the class name or the AUs
  double intensity = 1.0;  // multiplies every AU of the event
  // Seconds: starts rising, reaches full intensity, starts falling, back to rest.
  double onset = 0.0, apex = 0.0, offset = 0.0, end = 0.0;

  // Envelope in [0, 1] at time t: smoothstep up from onset to apex, 1 up to the offset,
  // smoothstep down to the end.
  double weight(double t) const;
  // "onset" (rising), "apex" (held), "offset" (falling) or "" (inactive) at time t.
  const char* phase(double t) const;
  std::string displayLabel() const;
};

struct PerformanceScript {
  static constexpr int kFormatVersion = 1;
  // Events may not start before this: every performance opens with a neutral second.
  static constexpr double kNeutralLead = 1.0;

  double fps = 25.0;
  double duration = 0.0;  // seconds; 0: one second after the last event ends
  std::vector<PerformanceEvent> events;

  double length() const;   // duration, or the last end + 1 s
  int frameCount() const;  // round(length · fps), frame i at time i / fps
  // FormatError naming `file` and the field ("events[3].apex") for a script that cannot be
  // performed: no events, times out of order, an event inside the neutral first second, a
  // class not in the class table or without action units, an AU the rig cannot perform.
  void check(const std::string& file) const;
};

// Every class of the class table except N (emotions, lower-face and upper-face AUs: mouth,
// eye and brow classes), one after another in table order: 0.3 s onset, 0.8 s apex,
// 0.3 s offset, 0.3 s of rest between events, at 25 fps.
PerformanceScript defaultPerformanceScript();
// FormatError/VersionError naming the file and the field.
PerformanceScript parsePerformanceScript(const std::string& text, const std::string& file);
PerformanceScript readPerformanceScript(const std::filesystem::path& path);
std::string serializePerformanceScript(const PerformanceScript& script);

struct PerformanceOptions {
  int subject = 0;          // the generator's subject number (folder bsNNN)
  std::uint64_t seed = 1;   // the generator's seed: with `subject`, who performs
  int take = 0;             // another take: other variation, camera and noise, same person
  double ptsNoise = 1.0;    // px, sd of the tracker noise on the reported points
  double headMotion = 0.0;  // degrees: amplitude of slow head rotation (0: still)
  bool leakage = true;      // a little of two random AUs per event, as the generator draws
  int imageWidth = 480, imageHeight = 600;  // photo / video frame size
  // InvalidArgument naming the member (PERSONA_CHECK_OPTION).
  void check() const;
};

struct PerformanceActive {
  int event = 0;  // index into the script's events
  std::string label;
  std::string className;
  double weight = 0.0;  // envelope
  std::string phase;    // "onset", "apex", "offset"
};

struct PerformanceFrame {
  int index = 0;
  double time = 0.0;
  // The class of the strongest active event when its weight is at least 0.5 ("" for an
  // event of AUs only), else "N".
  std::string className;
  std::vector<PerformanceActive> active;  // events with weight > 0, in script order
  std::map<std::string, double> actions;  // "AU12L" → intensity this frame (non-zero only)
  Eigen::Vector3d head = Eigen::Vector3d::Zero();  // yaw, pitch, roll in degrees
  Points2 truthImage;                              // 68 iBUG, noise-free image pixels
  Points2 points;                                  // the same with tracker noise (--pts-noise)
  Points3 landmarks;     // 68 iBUG on the face, head frame (mm; the .bnt frame of a scan)
  Points3 mask;          // the subject's control mask in the standard mask frame (K0), mm
  double maskRms = 0.0;  // its registration residual on the six stable points, mm
};

class SyntheticPerformer {
 public:
  // InvalidArgument for bad options, FormatError for a bad script (file "script").
  SyntheticPerformer(PerformanceScript script, PerformanceOptions options);
  ~SyntheticPerformer();
  SyntheticPerformer(const SyntheticPerformer&) = delete;
  SyntheticPerformer& operator=(const SyntheticPerformer&) = delete;

  const PerformanceScript& script() const;
  const PerformanceOptions& options() const;
  int frameCount() const;
  // AU intensities drawn for each event at full weight ("AU12L" → intensity).
  std::map<std::string, double> eventActions(int event) const;
  // One frame; thread-safe.
  PerformanceFrame frame(int index) const;
  // The photo of one frame through the generator's renderer; thread-safe.
  RgbImage image(int index) const;
  // The subject at rest (every event at weight 0), as frame(0) would give without noise.
  PerformanceFrame neutral() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// All frames, in order (on `threads` workers, 0: all cores).
std::vector<PerformanceFrame> performFrames(const SyntheticPerformer& performer,
                                            unsigned threads = 0, const Progress& progress = {});
// The frames' tracker points as a track (tracker "synth", one face, every frame a success,
// confidence 1, source "imported"); `videoPath` goes into the video info.
Track performanceTrack(const SyntheticPerformer& performer,
                       const std::vector<PerformanceFrame>& frames, const std::string& videoPath);
// The truth file (format "persona-performance-truth", version 1; see README.md).
std::string serializePerformanceTruth(const SyntheticPerformer& performer,
                                      const std::vector<PerformanceFrame>& frames);
void writePerformanceTruth(const std::filesystem::path& path, const SyntheticPerformer& performer,
                           const std::vector<PerformanceFrame>& frames);

// A truth file read back (the fields evaluation needs; `persona evaluate`).
struct PerformanceTruth {
  struct Event {
    std::string label, className;
    double onset = 0.0, apex = 0.0, offset = 0.0, end = 0.0;
  };
  struct Frame {
    int index = 0;
    double time = 0.0;
    std::string className;  // as written: the strongest event's class, "N" or ""
    Points3 mask;           // 95 vertices, K0 frame
    Points2 image;          // 68 iBUG points, noise-free, video pixels ("landmarks_image")
  };
  std::string file;
  int subject = 0, take = 0;
  std::uint64_t seed = 0;
  double fps = 0.0;
  std::vector<Event> events;
  std::vector<Frame> frames;  // frames[i].index == i
};
// FormatError naming the file and the field ("frames[3].mask"): another format, a newer
// version (VersionError), frames out of order, frame_count not the number of frames, a mask
// without the standard mask's vertex count, corrupt JSON.
PerformanceTruth parsePerformanceTruth(const std::string& text, const std::string& file);
PerformanceTruth readPerformanceTruth(const std::filesystem::path& path);
// FormatError (one line, naming both files) unless `b` performs the same script as `a`:
// the same fps, frame count and events (labels, classes, times), so frame i is the same
// script position in both.
void checkSameScript(const PerformanceTruth& a, const PerformanceTruth& b);

// Renders every frame through the generator's photo renderer into a video file (.avi: MJPG,
// .mp4: mp4v) at the script's frame rate, written under a temporary name and renamed when
// done. On cancel (progress) it stops after the frames rendered so far, keeps them under the
// real name and says so in `cancelled`. IoError naming the file when it cannot be written.
struct PerformanceVideo {
  int frames = 0;  // frames written
  bool cancelled = false;
};
PerformanceVideo writePerformanceVideo(const std::filesystem::path& path,
                                       const SyntheticPerformer& performer, unsigned threads = 0,
                                       const Progress& progress = {});

}  // namespace persona
