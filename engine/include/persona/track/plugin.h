#pragma once
// Tracker plugins: separate processes that find faces and landmarks in frames the engine
// decodes. A plugin lives in a folder with a manifest, plugin.json:
//   {"name": "faceapi", "kind": "tracker", "protocol": 1,
//    "command": ["node", "tracker.js"],            // run in the plugin's folder
//    "operations": ["detect", "landmarks"],
//    "outputs": {"scheme": "ibug68", "points": 68, "descriptor": 128},
//    "startup_timeout": 120, "frame_timeout": 20,  // seconds, optional
//    "crop_size": 160,                             // optional, landmark crops' longer side
//    "identity_threshold": 0.55}                   // optional, see PluginManifest
// A plugin whose scheme is "mediapipe478" sends MediaPipe's face mesh (478 or 468 points);
// the engine maps it to iBUG 68 with mediapipeToIbug() and keeps the mesh.
// The wire protocol (README.md, "Tracker plugin protocol"): newline-terminated JSON
// messages; a request that carries pixels is followed by exactly `bytes` raw RGB bytes.
#include <atomic>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "persona/core/error.h"
#include "persona/core/image.h"
#include "persona/track/track.h"

namespace persona {

inline constexpr int kPluginProtocolVersion = 1;
// Identity (track --face identity): a face whose descriptor is nearer than this (mean
// Euclidean distance to a person's descriptors) is that person, unless the plugin's manifest
// says otherwise. Set for face-api's 128-d descriptors (its own FaceMatcher uses 0.6).
inline constexpr double kDefaultIdentityThreshold = 0.55;

// A plugin failed: crashed, timed out, or sent something that is not the protocol.
// The message names the plugin and the frame.
class PluginError : public Error {
 public:
  PluginError(const std::string& plugin, int frame, const std::string& what);
  const std::string& plugin() const { return plugin_; }
  int frame() const { return frame_; }  // -1: during start-up

 private:
  std::string plugin_;
  int frame_;
};

struct PluginManifest {
  std::filesystem::path dir;   // the plugin's folder
  std::filesystem::path file;  // its plugin.json
  std::string name;
  std::string kind;  // "tracker"
  std::string description;
  int protocol = 0;
  std::vector<std::string> command;
  std::vector<std::string> operations;
  std::string scheme = "ibug68";  // or kMediaPipeMeshScheme
  int points = 68;                // points per face on the wire (68; 478 or 468 for a mesh)
  int descriptorSize = 0;         // 0: no face descriptors
  double startupTimeout = 120.0;
  double frameTimeout = 20.0;
  int cropSize = 160;  // landmark crops are scaled so their longer side is at most this
  // The descriptor distance below which two faces are one person ("identity_threshold"):
  // each tracker's descriptors have their own scale.
  double identityThreshold = kDefaultIdentityThreshold;
  // Settings for still photos (`persona landmarks`), under any the user gives: a slower,
  // surer detector where video needs speed ("photo_settings" in plugin.json).
  std::map<std::string, std::string> photoSettings;

  bool supports(const std::string& op) const;
};

// FormatError naming the manifest and the field for a bad manifest; VersionError when it
// asks for a newer protocol than this engine speaks.
PluginManifest readPluginManifest(const std::filesystem::path& manifest);

// Where plugins are looked for, in order (the first plugin of a name wins): `extra` (e.g.
// --plugins DIR), the folders of PERSONA_PLUGIN_PATH (':'-separated),
// <exe>/../share/persona/plugins next to the running executable (/proc/self/exe: the
// installed plugins), and plugins/ of the source tree only when the running executable
// lies inside the build tree the engine was built in.
std::vector<std::filesystem::path> pluginSearchPath(
    const std::vector<std::filesystem::path>& extra = {});
// Every <dir>/<name>/plugin.json on the path (first one wins per name). Unreadable
// manifests are reported in `problems` (when given) and skipped.
std::vector<PluginManifest> discoverPlugins(const std::vector<std::filesystem::path>& searchPath,
                                            std::vector<std::string>* problems = nullptr);
// InvalidArgument listing the plugins found when `name` is not among them.
PluginManifest findPlugin(const std::string& name,
                          const std::vector<std::filesystem::path>& searchPath);

// A tracker's answer for one face, in frame pixels.
struct FaceLandmarks {
  Points2 points;  // 68 iBUG points; empty when a landmark crop held no face
  Points2 mesh;    // the tracker's dense points (LandmarkTracker::meshScheme()), or empty
  std::optional<HeadPose> pose;  // when the tracker estimates one
};

// A face found by a detector, in frame pixels.
struct DetectedFace : FaceLandmarks {
  Box box;
  double score = 0.0;
  std::vector<float> descriptor;  // empty unless asked for and supported
};

// What the tracking loop needs from a tracker; TrackerProcess speaks it to a plugin.
class LandmarkTracker {
 public:
  virtual ~LandmarkTracker() = default;
  virtual std::string name() const = 0;
  virtual bool hasDescriptors() const = 0;
  // Scheme of FaceLandmarks::mesh (kMediaPipeMeshScheme), empty when the tracker has none.
  virtual std::string meshScheme() const { return {}; }
  // What the tracker says about itself (JSON object; "version" when it gives one).
  virtual std::string readyInfo() const { return "{}"; }
  // The descriptor distance below which two faces are one person (its manifest's).
  virtual double identityThreshold() const { return kDefaultIdentityThreshold; }
  // Faces in the whole frame.
  virtual std::vector<DetectedFace> detect(int frame, const RgbImage& image, bool descriptors) = 0;
  // The points for each box (frame pixels in, frame pixels out), one answer per box.
  virtual std::vector<FaceLandmarks> landmarks(int frame, const RgbImage& image,
                                               const std::vector<Box>& boxes) = 0;
};

struct PluginProcessOptions {
  double startupTimeout = 0;                    // seconds; 0: the manifest's value
  double frameTimeout = 0;                      // seconds; 0: the manifest's value
  std::map<std::string, std::string> settings;  // passed to the plugin's init
  int cropSize = 0;  // landmark crops' longer side at most this; 0: the manifest's value
  // When set and raised (e.g. Progress::cancelFlag()), a wait for the plugin stops within
  // a tenth of a second with persona::Cancelled; the plugin is then stopped.
  std::shared_ptr<std::atomic<bool>> cancel;
};

// Spawns the plugin (posix_spawn, pipes on stdin/stdout, stderr kept for messages) and
// waits for its "ready" answer. Every failure is a PluginError naming plugin and frame; after
// one, the process is gone and further calls throw again.
class TrackerProcess : public LandmarkTracker {
 public:
  TrackerProcess(const PluginManifest& manifest, const PluginProcessOptions& options = {});
  ~TrackerProcess() override;
  TrackerProcess(const TrackerProcess&) = delete;
  TrackerProcess& operator=(const TrackerProcess&) = delete;

  std::string name() const override;
  bool hasDescriptors() const override;
  std::string meshScheme() const override;
  double identityThreshold() const override;
  std::vector<DetectedFace> detect(int frame, const RgbImage& image, bool descriptors) override;
  std::vector<FaceLandmarks> landmarks(int frame, const RgbImage& image,
                                       const std::vector<Box>& boxes) override;
  const PluginManifest& manifest() const;
  // What the plugin said about itself in its ready message (e.g. backend, versions).
  std::string readyInfo() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace persona
