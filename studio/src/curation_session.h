#pragma once
// The Persona mode's logic without widgets: the workspace's Persona files, the one being
// curated (the workspace's original with its active curation edits replayed), edits through
// persona::Workspace::addCuration (validated by the engine's applyCuration, the same as
// `persona curate`), per-Persona undo/redo persisted in the workspace, the prune preview, and
// saving (Workspace::savePersona: atomic). Errors become message(), never a throw.
//
// It holds its own connection to the workspace file the review session opened (SQLite, WAL),
// so curation edits commit on their own, like scan edits.
#include <QObject>
#include <QString>
#include <QStringList>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "persona/persona/build.h"
#include "persona/persona/curate.h"
#include "persona/persona/persona.h"

namespace persona {
class Workspace;
struct CurationRecord;
}  // namespace persona

namespace studio {

// One row of the classes list.
struct CurationClassRow {
  QString component, label;
  bool composite = false;  // "c1/c2"
  int masks = 0, pruned = 0, frames = 0;
  int preferred = -1;
};

class CurationSession : public QObject {
  Q_OBJECT
 public:
  enum Level { Info, Warning, Error };
  explicit CurationSession(QObject* parent = nullptr);
  ~CurationSession() override;

  // Opens its own connection to the workspace file ("" closes). False with a message on error.
  bool setWorkspace(const QString& file);
  bool hasWorkspace() const { return ws_ != nullptr; }
  // The workspace's Persona sources.
  QStringList personaFiles() const;
  // Makes 'file' the Persona curated (adding it to the workspace's sources); "" closes it.
  bool openPersona(const QString& file);
  QString personaFile() const { return file_; }
  const persona::Persona* persona() const { return persona_ ? &*persona_ : nullptr; }

  std::vector<CurationClassRow> classRows() const;
  const persona::PersonaClass* findClass(const QString& component, const QString& label) const;

  // Edits; false (and a message naming what is wrong) when the engine refuses the edit.
  bool apply(const persona::CurationEdit& edit);
  bool deleteMask(const QString& component, const QString& label, int mask);
  bool moveMask(const QString& component, const QString& label, int mask, const QString& to);
  bool mergeClasses(const QString& component, const QString& label, const QString& into);
  bool splitClass(const QString& component, const QString& label, const std::vector<int>& masks,
                  const QString& newLabel);
  bool markPreferred(const QString& component, const QString& label, int mask);  // -1: clear
  bool prune(double l3Fraction);
  // What pruning with this l3 would remove from the curated Persona (nothing changes).
  std::vector<persona::PruneRemoval> prunePreview(double l3Fraction) const;

  bool canUndo() const;
  bool canRedo() const;
  bool undo();
  bool redo();
  // The Persona's curation edits (all states), oldest first.
  std::vector<persona::CurationRecord> history() const;

  // The actor's video and track the Persona names, resolved as given, else beside the Persona
  // file (empty when neither exists).
  std::filesystem::path actorVideo() const { return video_; }
  std::filesystem::path actorTrack() const { return track_; }
  // The mask drawn on its source frame: its 95 vertices in video pixels, by the similarity
  // (persona::procrustes) taking its 68 registered points (y flipped) onto the track's points
  // of that frame; nullopt without the track or the frame.
  std::optional<persona::Points2> maskInImage(const persona::PersonaMask& mask) const;

  // True when the curated Persona differs from the file on disk.
  bool unsaved() const;
  bool save();

 signals:
  void personaChanged();  // another Persona, an edit, an undo or a redo
  void saved(const QString& file);
  void message(int level, const QString& text);

 private:
  bool reload();
  template <typename F>
  bool guarded(const QString& what, F&& f);

  std::unique_ptr<persona::Workspace> ws_;
  QString file_;
  std::optional<persona::Persona> persona_;
  std::string fileIdentity_;  // personaIdentity() of the file as last read or saved
  std::filesystem::path video_, track_;
  std::map<int, persona::Points2> trackPoints_;  // frame → the actor's 68 points, video pixels
};

}  // namespace studio
