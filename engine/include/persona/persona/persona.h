#pragma once
// The Persona of an actor (method.md, stage 2; thesis §4.2.4, fig. 4.22): per facial
// component and per class ("c1" simple or "c1/c2" composite), the 3D control masks the actor
// made in that class, each with the video frame it came from. Stored as one versioned JSON
// file (format "persona-persona", README.md "Persona file"), written atomically.
//
// Frames: every mask is in the standard mask K0's frame (mm, x = subject's left, y up,
// z towards the viewer), with the standard mask's 95 vertices in its order.
#include <filesystem>
#include <string>
#include <vector>

#include "persona/core/landmarks.h"

namespace persona {

// Where a mask came from: the actor's video frame.
struct SourceFrame {
  std::string video;  // the track's video path (may be empty for imported tracks)
  int face = 0;       // face id in the track
  int frame = 0;      // frame index in the video
  double time = 0.0;  // seconds
};

struct PersonaMask {
  Points3 vertices;  // 95, K0 frame
  SourceFrame source;
  double score = 0.0;     // φ of the principal class c1 when the frame was classified
  std::string depthScan;  // the database scan whose Δz the mask carries ("" for upper-face classes)
};

struct PersonaClass {
  std::string label;               // "LFAU_12" or "LFAU_26/LFAU_27"
  std::vector<PersonaMask> masks;  // in frame order
  int framesClassified = 0;        // frames classified as this class (before pruning)
  int pruned = 0;                  // masks removed by pruning
  std::string depthSubject;  // lower-face classes: the database subject giving Δz ("bs004"), or ""
  // The mask a curator marked as the class's preferred one (index into masks), or -1. Driving
  // takes it when it ties with the nearest mask (README "Persona curation"; key "preferred",
  // written only when set, so uncurated files keep their bytes and identity).
  int preferred = -1;
};

struct PersonaComponent {
  std::string component;  // Component::name
  // The distance l3 is a fraction of (mm, on the actor's neutral): the mouth-corner distance
  // (48–54) for the mouth, the eye's own corner distance (36–39, 42–45) for eyes and brows.
  double referenceDistance = 0.0;
  std::vector<PersonaClass> classes;  // sorted by label
  const PersonaClass* find(const std::string& label) const;
};

// The neutral the actor's frames were compared with.
struct NeutralInfo {
  std::string rule;         // "frame" or "first-second"
  std::vector<int> frames;  // the frame indices it was taken from
  Points2 points;           // 68 iBUG points, mask frame (per-point median for first-second)
  Points3 mask;             // its 95-vertex mask (x, y by the derivation rules, z of K0)
};

struct PruneInfo {
  bool applied = false;
  double l3Fraction = 0.05;  // of each component's referenceDistance
  int removed = 0;
  // Each kept mask holds the mean of the masks pruned into it (build's default; method.md
  // §6, departure 15); false: removed masks are dropped (the thesis).
  bool merge = false;
};

// A face's own neutral 3D shape recovered from its head turning (persona/learn/
// shape_from_motion.h; docs/method.md departure 24): its masks take their neutral depth from
// it instead of K0's.
struct FaceShape {
  bool recovered = false;  // false: K0's depth (a frontal video, or too few still frames)
  Points3 points;          // 68 iBUG points, mask frame (recovered only)
  int frames = 0;          // still frames used
  double spreadDegrees = 0.0, rms = 0.0, depthChange = 0.0;  // MotionShape's figures
  double heldOutRms = 0.0, heldOutK0DepthRms = 0.0;          // its cross-validation
  std::string note;  // why it was not recovered, when it was asked for ("" otherwise)
};

// In words, for the CLI and the studio alike: "K0's depth" (and why, when it was asked for),
// or "own shape from head motion (30 still frames, head turning 14.1° RMS, ...)".
std::string describeShape(const FaceShape& shape);
// For JSON summaries: the file's "shape" object without its points, or {"source": "standard"}
// when not recovered; JSON text.
std::string shapeSummaryJson(const FaceShape& shape);

struct Persona {
  static constexpr int kFormatVersion = 1;
  std::string modelIdentity;  // modelIdentity() of the model it was built with
  std::string modelPath;      // as given when building (information only)
  std::string trackPath;      // the actor's track file
  std::string trackVideo;     // its video path
  int face = 0;
  std::string depthPolicy;  // "per-class-subject" or "nearest-scan"
  int depthSubjects = 1;    // per-class-subject: subjects whose Δz are averaged ("depth_subjects")
  NeutralInfo neutral;
  // How the actor's frames were registered: "2d" or "3d" (by head pose; key "registration",
  // written only for "3d", so 2D Personas keep their bytes and identity).
  std::string registration = "2d";
  FaceShape shape;  // key "shape", written only when recovered
  PruneInfo prune;
  int framesTotal = 0;                       // frames of the face in the track
  int framesTracked = 0;                     // successful ones
  int framesUsed = 0;                        // with at least one component classified (not unknown)
  std::vector<PersonaComponent> components;  // in the model's component order
  const PersonaComponent* find(const std::string& component) const;
  int maskCount() const;
};

std::string serializePersona(const Persona& p);
// FormatError naming the file and field for malformed content; VersionError for a file of a
// newer format version.
Persona parsePersona(const std::string& text, const std::string& fileNameForErrors);
Persona readPersona(const std::filesystem::path& path);
void writePersona(const std::filesystem::path& path, const Persona& p);  // atomic

// The Persona's identity: contentIdentity() of serializePersona(p), so the same Persona content
// gives the same identity whatever its file name; pruning again gives another. Keyframes
// record it (drive.h), so that they are never used with another Persona.
std::string personaIdentity(const Persona& p);

// persona::Error (one line) naming both identities when the Persona was built with another model.
void checkSameModel(const Persona& p, const std::string& modelIdentity,
                    const std::string& personaFile);

}  // namespace persona
