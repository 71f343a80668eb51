#pragma once
// A studio workspace: one SQLite file that refers to a scan database, work folders, models,
// tracks and Personas, and stores every manual edit made while reviewing scans and every
// curation edit of a Persona (persona/curate.h).
//
// Durability: every edit, undo and redo is committed in its own transaction (WAL journal,
// synchronous=FULL) before the call returns, so killing the process at any moment loses no
// edit whose call has returned.
//
// Undo/redo (persisted), per scan: edits are Active, Undone or Discarded. undo(scan) marks
// the scan's newest Active edit Undone; redo(scan) makes its oldest Undone edit Active again;
// a new edit of a scan discards that scan's Undone edits (its redo branch) and no other's.
// Within a scan, Undone ids are therefore always greater than Active ids. Without a scan,
// undo() and redo() take the newest Active / oldest Undone edit of any scan (which keeps
// that rule). The effective correction of a scan replays its Active edits in id order.
//
// Curation edits follow the same rules per Persona file: undoCuration(persona) /
// redoCuration(persona), a new edit discards that Persona's redo branch. On its first edit a
// Persona file's text is stored as its original; the curated Persona is the original with
// the active edits replayed in id order, and savePersona() writes it over the file atomically.
//
// Track corrections (landmarks dragged on a track's video frames) follow the same rules per
// track file: undoTrackCorrection(track) / redoTrackCorrection(track); the track's
// corrections are its active edits replayed in id order (a later edit of the same face, frame
// and point replaces an earlier one, a removal takes the point back to the tracker's).
//
// Coordinates of landmark and contour edits are in the scan frame (mm, see scan_result.h).
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "persona/core/landmarks.h"
#include "persona/persona/curate.h"
#include "persona/persona/persona.h"
#include "persona/prep/scan_result.h"
#include "persona/track/corrections.h"

namespace persona {

// Keyframes: a `persona drive` output (it names the user's track); Video: a video to track.
enum class SourceKind { Database, WorkFolder, Model, Track, Persona, Keyframes, Video };
std::string_view toString(SourceKind k);

struct WorkspaceSource {
  SourceKind kind = SourceKind::Database;
  std::filesystem::path path;  // absolute
  std::string addedAt;         // ISO 8601 UTC
};

enum class EditKind {
  Landmark,  // move of iBUG landmark 'point'
  Contour,   // move of contour point 'point' (0..15)
  Decision,  // accept (accepted = true) or reject with a reason (text)
  Note,      // free text about the scan
  Reset      // back to the automatic landmarks and contour of the scan
};
std::string_view toString(EditKind k);

enum class EditState { Active, Undone, Discarded };
std::string_view toString(EditState s);

struct Edit {
  std::int64_t id = 0;
  std::string scan;  // scan stem
  EditKind kind = EditKind::Note;
  int point = -1;                   // Landmark / Contour
  Point3 value = Point3::Zero();    // Landmark / Contour: the new position
  std::optional<Point3> before;     // the value the edit replaced (what was shown)
  std::optional<Point3> automatic;  // the automatic (preprocessing) value
  bool accepted = false;            // Decision
  std::string text;                 // Decision: reason; Note: the note
  std::string author;
  std::string at;  // ISO 8601 UTC, milliseconds
  EditState state = EditState::Active;
};

// The state of one scan after replaying its active edits.
struct ScanReview {
  std::map<int, Point3> landmarks;  // corrected iBUG points
  std::map<int, Point3> contour;    // corrected contour points
  std::optional<bool> accepted;
  std::string reason;
  std::vector<std::string> notes;
  bool corrected() const { return !landmarks.empty() || !contour.empty(); }
};

// One stored curation edit of a Persona file.
struct CurationRecord {
  std::int64_t id = 0;
  std::filesystem::path persona;  // the Persona file, absolute
  CurationEdit edit;
  std::string description;  // applyCuration's line, as the edit was made
  std::string replaced;     // curationReplaced(): the classes as they were before the edit
  std::string author;
  std::string at;  // ISO 8601 UTC, milliseconds
  EditState state = EditState::Active;
};

// One stored correction of a track's landmark on one frame.
struct TrackCorrectionRecord {
  std::int64_t id = 0;
  std::filesystem::path track;  // the track file, absolute
  bool removal = false;         // true: the point back at the tracker's position
  // face, frame, point; position (not for a removal); author and time of the edit.
  TrackCorrection correction;
  std::optional<Point2> before;   // the position the edit replaced (what was shown)
  std::optional<Point2> tracked;  // the tracker's position
  EditState state = EditState::Active;
};

class Workspace {
 public:
  // 2: sources of kind keyframes and video. 3: Persona curation (personas, curation_edits,
  // curation_history). 4: track corrections (track_corrections, track_correction_history).
  // Older workspaces are migrated on open.
  static constexpr int kSchemaVersion = 4;

  // Creates a new workspace file (IoError if it exists or cannot be written).
  static Workspace create(const std::filesystem::path& file, std::string author);
  // Opens an existing one; FormatError if it is not a workspace, VersionError if newer.
  static Workspace open(const std::filesystem::path& file, std::string author);
  Workspace(Workspace&&) noexcept;
  Workspace& operator=(Workspace&&) noexcept;
  ~Workspace();

  const std::filesystem::path& file() const;
  const std::string& author() const;

  // Sources. Adding the same kind and path twice keeps one row.
  void addSource(SourceKind kind, const std::filesystem::path& path);
  void removeSource(SourceKind kind, const std::filesystem::path& path);
  std::vector<WorkspaceSource> sources() const;
  std::vector<std::filesystem::path> sources(SourceKind kind) const;
  // The first database / work folder, or empty.
  std::filesystem::path database() const;
  std::filesystem::path workFolder() const;

  // Edits; each is committed before returning and returns its id.
  std::int64_t moveLandmark(const std::string& scan, int index, const Point3& value,
                            const std::optional<Point3>& before,
                            const std::optional<Point3>& automatic);
  std::int64_t moveContourPoint(const std::string& scan, int index, const Point3& value,
                                const std::optional<Point3>& before,
                                const std::optional<Point3>& automatic);
  std::int64_t decide(const std::string& scan, bool accepted, const std::string& reason = {});
  std::int64_t addNote(const std::string& scan, const std::string& note);
  std::int64_t resetToAutomatic(const std::string& scan);

  // 'scan' empty: any scan.
  bool canUndo(const std::string& scan = {}) const;
  bool canRedo(const std::string& scan = {}) const;
  // The edit that was undone / redone, or nullopt when there is nothing to do.
  std::optional<Edit> undo(const std::string& scan = {});
  std::optional<Edit> redo(const std::string& scan = {});

  // Every edit (all states) in id order; 'scan' empty = all scans.
  std::vector<Edit> edits(const std::string& scan = {}) const;
  std::optional<Edit> edit(std::int64_t id) const;
  // Active edits of the undo stack, oldest first, and undone edits, next redo first
  // ('scan' empty: of every scan).
  std::vector<Edit> undoStack(const std::string& scan = {}) const;
  std::vector<Edit> redoStack(const std::string& scan = {}) const;

  ScanReview review(const std::string& scan) const;
  std::map<std::string, ScanReview> reviews() const;
  // What `persona prep --workspace` applies: per scan stem, the corrected x, y of landmarks
  // and contour points and the accept/reject decision. Scans without any effective
  // correction are left out.
  Corrections corrections() const;

  // Curation of Persona files (paths made absolute). addCuration validates the edit against
  // the curated Persona (applyCuration's InvalidArgument, nothing stored) and commits it;
  // on a Persona's first edit its file is read (IoError / FormatError naming it) and kept as
  // the original. Returns the edit's id.
  std::int64_t addCuration(const std::filesystem::path& persona, const CurationEdit& edit);
  // Every edit of the Persona (all states) in id order; active ones oldest first; undone
  // ones next redo first.
  std::vector<CurationRecord> curationEdits(const std::filesystem::path& persona) const;
  std::vector<CurationRecord> curationUndoStack(const std::filesystem::path& persona) const;
  std::vector<CurationRecord> curationRedoStack(const std::filesystem::path& persona) const;
  std::optional<CurationRecord> undoCuration(const std::filesystem::path& persona);
  std::optional<CurationRecord> redoCuration(const std::filesystem::path& persona);
  // The Persona files with curation edits.
  std::vector<std::filesystem::path> curatedPersonaFiles() const;
  // The stored original (the file itself before any edit), and it with the active edits.
  Persona originalPersona(const std::filesystem::path& persona) const;
  Persona curatedPersona(const std::filesystem::path& persona) const;
  // Writes curatedPersona() over the Persona file atomically (core/files.h: the file is the
  // old or the new one, never half) and records its identity and time; returns the identity.
  std::string savePersona(const std::filesystem::path& persona);
  // personaIdentity() of the last save, or "" when never saved.
  std::string savedPersonaIdentity(const std::filesystem::path& persona) const;

  // Track corrections (paths made absolute); each is committed before returning and returns
  // its id. InvalidArgument for a landmark index outside 0..67, a negative face or frame, a
  // position that is not finite.
  std::int64_t correctTrackPoint(const std::filesystem::path& track, int face, int frame, int point,
                                 const Point2& position, const std::optional<Point2>& before,
                                 const std::optional<Point2>& tracked);
  std::int64_t removeTrackCorrection(const std::filesystem::path& track, int face, int frame,
                                     int point, const std::optional<Point2>& before,
                                     const std::optional<Point2>& tracked);
  // Every edit of the track (all states) in id order; active ones oldest first; undone ones
  // next redo first.
  std::vector<TrackCorrectionRecord> trackCorrectionEdits(const std::filesystem::path& track) const;
  std::vector<TrackCorrectionRecord> trackCorrectionUndoStack(
      const std::filesystem::path& track) const;
  std::vector<TrackCorrectionRecord> trackCorrectionRedoStack(
      const std::filesystem::path& track) const;
  std::optional<TrackCorrectionRecord> undoTrackCorrection(const std::filesystem::path& track);
  std::optional<TrackCorrectionRecord> redoTrackCorrection(const std::filesystem::path& track);
  // The track's effective corrections (its active edits replayed), what build and drive apply
  // (persona/track/corrections.h; default falloff; `track` the track file, `file` names the
  // workspace for errors). Empty points when it has none.
  TrackCorrections trackCorrections(const std::filesystem::path& track) const;
  // trackCorrections(track) without what no longer fits `current`, the track file as it is now
  // (it was tracked again since): a correction whose face or frame is not tracked in it, or
  // whose recorded tracker's position is not the track's point there. Each one left out is
  // described in `stale` ("face 0, frame 12, point 48: ..."); the edits stay in the workspace.
  TrackCorrections currentTrackCorrections(const std::filesystem::path& track, const Track& current,
                                           std::vector<std::string>* stale = nullptr) const;
  // The track files with correction edits.
  std::vector<std::filesystem::path> correctedTracks() const;

  // PRAGMA integrity_check and foreign_key_check; the first problem found, or "ok".
  std::string checkIntegrity() const;

  struct Impl;  // defined in the engine's source (SQLite stays private)

 private:
  explicit Workspace(std::unique_ptr<Impl> impl);
  // The active edits replayed; with `current`, without those that do not fit it.
  TrackCorrections effectiveCorrections(const std::filesystem::path& track, const Track* current,
                                        std::vector<std::string>* stale) const;
  std::unique_ptr<Impl> impl_;
};

}  // namespace persona
