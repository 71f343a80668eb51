#pragma once
// The Preview mode's logic, without widgets: the inputs (a keyframes file of the workspace,
// the Persona it was driven from, the user's track, both videos, the avatar), the frame
// shown, which mask drives the avatar (the Persona's choice or the user's own mask K_U) and
// the play state. Everything shown comes from the engine: persona::avatar::planPreview()
// (the same per-frame masks and actor choice as `persona preview`), the avatar's Deformer,
// the video module through VideoFrames. Jobs on the review session's TaskRunner: loading
// the inputs, exporting the preview video (persona::avatar::writePreview, as `persona
// preview`) and driving again with another user neutral frame (persona::drive, as `persona
// drive --neutral N`), whose keyframes join the workspace.
#include <QElapsedTimer>
#include <QObject>
#include <QString>
#include <QStringList>
#include <QTimer>
#include <memory>
#include <optional>

#include "persona/avatar/default_avatar.h"
#include "persona/avatar/preview.h"
#include "persona/persona/drive.h"
#include "persona/persona/persona.h"
#include "persona/track/track.h"
#include "video_frames.h"

namespace persona::avatar {
class Deformer;
class AvatarRenderer;
}  // namespace persona::avatar

namespace studio {

class ReviewSession;

// Everything a preview of one keyframes file needs, read from disk (on a worker thread).
struct PreviewInputs {
  QString keyframesFile, personaFile, trackFile, userVideo, actorVideo, modelFile;
  persona::DriveResult keyframes;
  persona::Persona persona;
  persona::Track track;
  persona::avatar::BoundAvatar avatar;
  persona::avatar::PreviewPlan plan;  // with the user's own masks
  std::shared_ptr<persona::avatar::Deformer> deformer;
  std::vector<std::string> notes;  // how paths were resolved, for the log
};

// Reads the inputs of a keyframes file: its Persona (the path it records, else a Persona
// source of the workspace with the same identity), the user's track it names, the track's
// video (else a video source of the workspace with that file name), the Persona's actor
// video, the avatar (empty: the default one). persona::Error naming the file otherwise.
PreviewInputs readPreviewInputs(const std::filesystem::path& keyframes,
                                const std::vector<std::filesystem::path>& personaSources,
                                const std::vector<std::filesystem::path>& videoSources,
                                const std::vector<std::filesystem::path>& modelSources,
                                const std::filesystem::path& avatarMesh = {}, int blend = 0);

class PreviewSession : public QObject {
  Q_OBJECT
 public:
  enum class Driver { Persona, UserMask };
  explicit PreviewSession(ReviewSession* review, QObject* parent = nullptr);
  ~PreviewSession() override;

  ReviewSession* review() const { return review_; }
  // The workspace's keyframes sources (absolute paths).
  QStringList keyframesFiles() const;
  // The avatar mesh (its binding beside it); empty: the default avatar. Used by the next load.
  void setAvatarMesh(const QString& mesh) { avatarMesh_ = mesh; }
  QString avatarMesh() const { return avatarMesh_; }
  // Reads the inputs on a worker thread; loaded() or message(Error) when done. While another
  // job runs, the load waits for it to end.
  bool load(const QString& keyframesFile);
  // The same, at once (tests, the benchmark); false and message(Error) on failure.
  bool loadNow(const QString& keyframesFile);
  bool isLoaded() const { return in_ != nullptr; }
  const PreviewInputs* inputs() const { return in_.get(); }

  // Frames are positions in the keyframes' frame list (every frame of the user's face).
  int frameCount() const;
  int position() const { return position_; }
  int videoFrame() const;                          // the user video's frame index at the position
  int positionOfVideoFrame(int videoFrame) const;  // -1 when the face has no such frame
  double fps() const;  // the user video's rate (25 when the track does not say)
  void setPosition(int position);
  void step(int delta);
  // The position of the next (previous) keyframe, or the last (first) position.
  int keyframeAfter() const;
  int keyframeBefore() const;

  Driver driver() const { return driver_; }
  void setDriver(Driver d);

  bool playing() const { return playing_; }
  void setPlaying(bool on);
  void togglePlaying() { setPlaying(!playing_); }

  // At the position: the component lines of the user pane (userComponentLine), the
  // actor choice, the avatar's mask for the driver and its deformed vertices.
  QStringList componentTexts() const;
  const persona::avatar::PreviewFrame* planFrame() const;
  const persona::DrivenFrame* drivenFrame() const;
  const persona::Points3& avatarMask() const;
  const persona::avatar::Vertices& avatarVertices();
  // The avatar at the position drawn by the engine's software renderer (AvatarRenderer, as
  // `persona preview` draws it), width × height: what playback shows, several times faster
  // than VTK on a machine without a GPU.
  const persona::RgbImage& avatarImage(int width, int height);

  // Video frames (nullptr while not decoded): the user's at the position (decoding ahead),
  // the actor's chosen source frames and neutral frames, the user's neutral frame.
  VideoFrames* userFrames() const { return userFrames_.get(); }
  VideoFrames* actorFrames() const { return actorFrames_.get(); }
  VideoFrames* userNeutralFrames() const { return userNeutral_.get(); }

  // Drives the Persona again with the user's neutral taken from video frame 'videoFrame'
  // (persona::drive with NeutralChoice Frame, the keyframes' face and match), writes the
  // keyframes beside the current ones (STEM.neutral-N.keyframes.json), adds them to the
  // workspace and loads them. A background job.
  bool redriveWithNeutral(int videoFrame);
  static QString redrivePath(const QString& keyframesFile, int videoFrame);
  // persona::avatar::writePreview to 'out' (video file or folder), a background job.
  bool exportPreview(const QString& out, const persona::avatar::PreviewOptions& options);

 signals:
  void loaded();
  void positionChanged(int position);
  void driverChanged();
  void playingChanged(bool playing);
  void keyframesAdded(const QString& file);
  void exported(const QString& out, int frames);

 private:
  void adopt(std::unique_ptr<PreviewInputs> in);
  void tick();
  void error(const QString& what, const std::exception& e);

  ReviewSession* review_;
  QString avatarMesh_;
  QString pending_;  // a load waiting for the running job
  QList<QMetaObject::Connection> pendingConnections_;
  std::unique_ptr<PreviewInputs> in_;
  std::unique_ptr<VideoFrames> userFrames_, actorFrames_, userNeutral_;
  int position_ = 0;
  Driver driver_ = Driver::Persona;
  bool playing_ = false;
  QTimer timer_;
  QElapsedTimer clock_;
  int playFrom_ = 0;
  persona::avatar::Vertices vertices_;
  std::unique_ptr<persona::avatar::AvatarRenderer> renderer_;
  int rendererWidth_ = 0, rendererHeight_ = 0;
  persona::RgbImage avatarImage_;
  int verticesFor_ = -1;
  Driver verticesDriver_ = Driver::Persona;
};

}  // namespace studio
