#pragma once
// The pipeline from the studio (persona_studio_logic: Qt6::Core and the engine): train a
// model from the workspace's work folder, estimate a track's neutral, build a Persona, drive
// it with a user's track, track a video through a tracker plugin, each as a background job on its
// own TaskRunner (progress, Cancel) calling the same engine functions as `persona train`, `track`,
// `neutral`, `build` and `drive` (persona/learn/train_work.h, persona/track/track_video.h,
// persona/persona/pipeline.h), so both give the same files. Every job keeps its log (progress
// steps, warnings, the outcome), which also goes to the session's message() (the Log panel); a
// finished job adds its output to the workspace's sources (kinds model, track, persona, keyframes).
// Outputs are written atomically by the engine after the work, so a cancelled or failed job leaves
// no file and no source.
#include <QObject>
#include <QString>
#include <QStringList>
#include <any>
#include <functional>
#include <optional>
#include <vector>

#include "persona/learn/training.h"
#include "persona/persona/build.h"
#include "persona/persona/drive.h"
#include "persona/persona/pipeline.h"
#include "persona/track/track_video.h"
#include "persona/workspace/workspace.h"

namespace studio {

class ReviewSession;
class TaskRunner;

struct PipelineJob {
  enum State { Running, Finished, Failed, Cancelled };
  int id = 0;
  QString title;  // "Train model.json", ...
  State state = Running;
  QStringList log;
  QString output;  // the file written (when finished)
};
QString toDisplay(PipelineJob::State s);

// One model, track, Persona or keyframes source of the workspace with its state in words:
// "missing" when the file is gone, otherwise what it holds ("5 components", "2 faces, 40
// frames", "built with this model", "keyframes of 30 frames").
struct PipelineSource {
  persona::SourceKind kind = persona::SourceKind::Model;
  QString path;
  bool present = false;
  QString state;
};

class Pipeline : public QObject {
  Q_OBJECT
 public:
  explicit Pipeline(ReviewSession* session, QObject* parent = nullptr);
  ~Pipeline() override;

  TaskRunner* tasks() const { return tasks_; }
  ReviewSession* session() const { return session_; }
  bool busy() const;
  void cancel();

  // Each starts a job (false, with a message, when another pipeline job runs or there is no
  // workspace). 'reportDir' may be empty (no report).
  bool train(const QString& workFolder, const QString& modelFile, const QString& reportDir,
             const persona::TrainOptions& options);
  // The faces the tracker plugin detects in frame 'frame' of a video (facesDetected()); a
  // click on one then gives the follow start point (persona::followFaceAt).
  bool detectFaces(const QString& video, int frame, const persona::TrackerChoice& tracker);
  // `persona track`: the whole video through the plugin into a track file. A plugin failure
  // keeps the frames done (written, with a warning, as the CLI does); a cancel writes nothing.
  bool track(const QString& video, const QString& trackFile, const persona::TrackerChoice& tracker,
             const persona::TrackOptions& options);
  bool estimateNeutral(const QString& trackFile, const QString& modelFile, int face,
                       const persona::NeutralChoice& choice,
                       persona::Registration mode = persona::Registration::Pose3D);
  // Build and drive apply the workspace's corrections of the track first (read when the job
  // starts; persona::Workspace::trackCorrections, as `persona build --corrections` applies a
  // corrections file).
  bool build(const QString& modelFile, const QString& trackFile, const QString& personaFile,
             const persona::BuildOptions& options);
  bool drive(const QString& modelFile, const QString& personaFile, const QString& trackFile,
             const QString& keyframesFile, const persona::DriveOptions& options);

  const std::vector<PipelineJob>& jobs() const { return jobs_; }
  const PipelineJob* job(int id) const;
  // The last detection (detectFaces): the frame and its faces.
  const persona::FrameFaces& faces() const { return faces_; }
  // The last neutral estimate (estimateNeutral), per face.
  const std::vector<persona::FaceNeutral>& neutrals() const { return neutrals_; }

  // The workspace's models, tracks, Personas and keyframes (in that order) with their state.
  std::vector<PipelineSource> sources() const;
  // The workspace's work folder ("" when none).
  QString workFolder() const;

 signals:
  void jobsChanged();
  void jobLogged(int id, const QString& line);
  void jobEnded(int id, int state);
  void sourcesChanged();
  void neutralsChanged();
  void facesDetected();

 private:
  // The workspace's corrections of the track, nothing when it has none.
  std::optional<persona::TrackCorrections> trackCorrections(
      const std::filesystem::path& track) const;
  using Work = std::function<std::any(const persona::Progress&)>;
  using Done = std::function<QStringList(std::any)>;  // on the GUI thread: lines for the log
  bool start(const QString& title, std::optional<persona::SourceKind> kind, const QString& output,
             Work work, Done done);
  void log(int id, const QString& line, int level = 0);
  PipelineJob* find(int id);

  ReviewSession* session_;
  TaskRunner* tasks_;
  std::vector<PipelineJob> jobs_;
  std::vector<persona::FaceNeutral> neutrals_;
  persona::FrameFaces faces_;
  int running_ = 0;  // id of the running job, 0 when none
  QString lastProgress_;
};

}  // namespace studio
