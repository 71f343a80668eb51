#pragma once
// A studio workspace: one SQLite file that refers to a scan database, work folders, models,
// tracks and Personas, and stores every manual edit made while reviewing scans.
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
// Coordinates of landmark and contour edits are in the scan frame (mm, see scan_result.h).
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "persona/core/landmarks.h"
#include "persona/prep/scan_result.h"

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

class Workspace {
 public:
  // 2: sources of kind keyframes and video. Older workspaces are migrated on open.
  static constexpr int kSchemaVersion = 2;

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

  // PRAGMA integrity_check and foreign_key_check; the first problem found, or "ok".
  std::string checkIntegrity() const;

  struct Impl;  // defined in the engine's source (SQLite stays private)

 private:
  explicit Workspace(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace persona
