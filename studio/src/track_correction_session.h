#pragma once
// Landmark correction on a track's video frames, without widgets: the workspace's tracks, the
// one open with its face and frame, the workspace's corrections of it
// (persona::Workspace::trackCorrections) and the track they give through the engine's
// persona::correctTrack (what the Pipeline's Build and Drive and `persona build
// --corrections` apply), corrections committed to the workspace as they are made, and undo /
// redo per track across restarts. Errors become message(), never a throw.
//
// It holds its own connection to the workspace file (SQLite, WAL), like CurationSession.
#include <QObject>
#include <QString>
#include <QStringList>
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include "persona/track/corrections.h"
#include "persona/track/track.h"

namespace persona {
class Workspace;
struct TrackCorrectionRecord;
}  // namespace persona

namespace studio {

class TrackCorrectionSession : public QObject {
  Q_OBJECT
 public:
  enum Level { Info, Warning, Error };
  explicit TrackCorrectionSession(QObject* parent = nullptr);
  ~TrackCorrectionSession() override;

  // Opens its own connection to the workspace file ("" closes). False with a message on error.
  bool setWorkspace(const QString& file);
  bool hasWorkspace() const { return ws_ != nullptr; }
  // The workspace's track sources.
  QStringList trackFiles() const;
  // Reads the track and its corrections (adding it to the workspace's sources); "" closes.
  // Opens at its first face and the first frame where that face is tracked.
  bool openTrack(const QString& file);
  QString trackFile() const { return file_; }
  // The track's video: its recorded path, else a file of that name beside the track; empty
  // when neither exists.
  std::filesystem::path video() const { return video_; }
  const persona::Track* tracked() const { return tracked_ ? &*tracked_ : nullptr; }
  const persona::Track* corrected() const { return corrected_ ? &*corrected_ : nullptr; }
  const persona::TrackCorrections& corrections() const { return corrections_; }
  // The workspace's corrections of this track left out because the track file was tracked
  // again since they were made (Workspace::currentTrackCorrections), one line each.
  const std::vector<std::string>& staleCorrections() const { return stale_; }

  std::vector<int> faceIds() const;
  int face() const { return face_; }
  void setFace(int id);
  int frame() const { return frame_; }
  void setFrame(int index);
  int frameCount() const;  // the video's, else one past the last frame of the track

  // The current frame's points as tracked and as corrected (68, video pixels); nullptr when
  // the face is not tracked on it.
  const persona::Points2* trackedPoints() const;
  const persona::Points2* correctedPoints() const;
  // Whether point 'point' is corrected on the current frame itself (a keyframe of it).
  bool isKeyframe(int point) const;
  // Frames of the current face with at least one correction, ascending.
  std::vector<int> keyframes() const;

  // Commits a correction of the current face and frame; false (with a message) when it is
  // refused (no track, the face not tracked on the frame).
  bool correct(int point, double x, double y);
  // The point back at the tracker's position on this frame (a removal edit).
  bool removeCorrection(int point);
  bool canUndo() const;
  bool canRedo() const;
  bool undo();
  bool redo();
  // The track's correction edits (all states), oldest first.
  std::vector<persona::TrackCorrectionRecord> history() const;

 signals:
  void trackChanged();        // another track or face
  void frameChanged();        // another frame
  void correctionsChanged();  // an edit, an undo or a redo
  void message(int level, const QString& text);

 private:
  bool reload();
  template <typename F>
  bool guarded(const QString& what, F&& f);

  std::unique_ptr<persona::Workspace> ws_;
  QString file_;
  std::filesystem::path video_;
  std::optional<persona::Track> tracked_, corrected_;
  persona::TrackCorrections corrections_;
  std::vector<std::string> stale_;  // the workspace's corrections that no longer fit the track
  int face_ = -1;
  int frame_ = 0;
};

}  // namespace studio
