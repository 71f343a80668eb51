#pragma once
// Evaluating style transfer on synthetic performances (method.md, evaluation; thesis
// Tables 5.1/5.2): an actor and a user perform the same script, the user drives the actor's
// Persona, and at every paired frame (same index = same script position) and component the
// Persona's choice K_P and the user's own mask K_U are compared with the actor's own truth
// mask K_A by the symmetric modified Hausdorff distance (3D, the component's vertices,
// componentVertices). A ratio MHD(K_P, K_A) / MHD(K_U, K_A) below 1 means the Persona's
// mask is nearer the actor's own expression than the user's face is: the style moved.
#include <filesystem>
#include <string>
#include <vector>

#include "persona/learn/components.h"
#include "persona/persona/drive.h"
#include "persona/synth/performance.h"

namespace persona {

// One component of one paired frame.
struct EvaluatedComponent {
  int frame = 0;
  double time = 0.0;
  std::string component;
  std::string truthClass;   // the truth frame's class as the component counts it (componentLabel)
  std::string userClass;    // the user's classification ("" unknown; "c1/c2" composite)
  bool correct = false;     // c1 of the user's class is the truth class
  bool lenient = false;     // the same or an accepted confusion (acceptedConfusion)
  bool matched = false;     // a Persona mask was chosen: the distances below are set
  double mhdUser = 0.0;     // MHD(K_U, K_A), mm
  double mhdPersona = 0.0;  // MHD(K_P, K_A), mm
  bool hasRatio = false;    // matched and MHD(K_U, K_A) > 0
  double ratio = 0.0;       // MHD(K_P, K_A) / MHD(K_U, K_A)
};

// Aggregates over a set of component-frames (a class of a component, a component, all).
struct EvaluationStats {
  int frames = 0;  // component-frames with a truth class (recognition counted on these)
  int correct = 0, lenient = 0;
  int matched = 0;                           // with a Persona mask
  int paired = 0;                            // with a ratio
  double meanUser = 0.0, meanPersona = 0.0;  // means of the MHDs over the paired frames, mm
  double meanRatio = 0.0;                    // mean of the per-frame ratios: the headline figure
  double ratioOfMeans = 0.0;                 // meanPersona / meanUser
  double accuracy() const { return frames ? static_cast<double>(correct) / frames : 0.0; }
  double lenientAccuracy() const { return frames ? static_cast<double>(lenient) / frames : 0.0; }
};

// One paired frame of a class, to look at: the component's vertices (componentVertices, K0
// frame, mm) of the actor's truth K_A, the user's own mask K_U and the Persona's choice K_P.
struct EvaluationExample {
  int frame = -1;  // -1: the class has no paired frame
  double ratio = 0.0;
  Points3 actor, user, persona;
};

struct EvaluationClass {
  std::string component, label;
  EvaluationStats stats;
  // The paired frame of median ratio (the lower one of the two middle ones for an even count;
  // the earlier frame among equal ratios).
  EvaluationExample example;
};

struct EvaluationComponent {
  std::string component;
  EvaluationStats stats;
  int tracked = 0;   // user frames with the face tracked
  int switches = 0;  // changes of the matched Persona class between consecutive matches
  double coverage() const { return tracked ? static_cast<double>(stats.matched) / tracked : 0.0; }
};

struct EvaluationResult {
  std::string userTruth, actorTruth;
  int userSubject = 0, actorSubject = 0;
  int frames = 0, tracked = 0, keyframes = 0;
  std::vector<EvaluatedComponent> rows;         // every component of every tracked frame
  std::vector<EvaluationClass> classes;         // per component and truth class
  std::vector<EvaluationComponent> components;  // per component
  EvaluationStats overall;                      // every component-frame
  int classSwitches = 0;                        // summed over the components
  // How both sides' masks were made, which both MHDs depend on: the registration, and where
  // each face's neutral depth came from (the actor's Persona's shape, the user's from drive).
  Registration registration = Registration::Image2D;
  FaceShape actorShape, userShape;
  double keyframeCoverage() const {
    return tracked ? static_cast<double>(keyframes) / tracked : 0.0;
  }
  // The goal: overall mean ratio ≤ 0.5 and < 1 for every class with at least
  // minFrames paired frames.
  static constexpr int kMinClassFrames = 10;
  bool goalMet() const;
};

// Changes of the matched Persona class between consecutive matched frames of component k
// (the drive summary's "switches").
int classSwitches(const DriveResult& r, std::size_t component);

// FormatError (one line, naming the file) when the two truth files are not of the same
// script (checkSameScript) or the drive has another frame count than the user's truth.
// actorShape: the driven Persona's (Persona::shape).
EvaluationResult evaluate(const DriveResult& drive, const FaceShape& actorShape,
                          const PerformanceTruth& userTruth, const PerformanceTruth& actorTruth,
                          ClassMapping mapping);

// "persona-evaluation" version 1 (README.md): summary, per class and component, per frame.
std::string evaluationJson(const EvaluationResult& r);
// One self-contained page: the tables, an inline SVG plot of both MHDs over time, and per class
// its example frame's three masks drawn over each other (front and side views).
std::string evaluationHtml(const EvaluationResult& r);
// DIR/evaluation.json and DIR/evaluation.html, each atomic.
void writeEvaluation(const std::filesystem::path& dir, const EvaluationResult& r);

}  // namespace persona
