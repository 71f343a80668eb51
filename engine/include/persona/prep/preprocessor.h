#pragma once
// Preprocessing of one scan (thesis §4.1.1–4.1.4 for iBUG 68) and of a whole database.
//
// Per scan: 2D→3D registration of the .lm2 hand landmarks onto the x, y of the .lm3 ones
// (Procrustes, no reflection; scan_from_image maps image (x, −y) to scan x, y); the 68 .pts
// points through it; hole filling inside the hull of the control mask's 2D vertices; depth
// look-up; face contour; the mask (derivation rules of the mask topology) in 3D; its
// registration to the standard mask K0 on the six stable points; quality flags.
//
// mask_from_scan uses the six stable points of the thesis, for iBUG 68: inner eye corners 39
// and 42, nose tip 30, nostrils 31 and 35, upper-lip middle 51. They are the points that
// expressions move least — the inner canthi sit on the orbit bone, the nose tip and wings on
// cartilage that no facial muscle of the FACS units moves much — while spanning the face in
// x (eyes, nostrils), y (eyes to lip) and z (nose tip in front of the eyes), so the fit is
// well conditioned. Outer eye corners move with squints and closures (AU 6, 43), brows and
// lips with most units and the jaw with AU 26/27; 51 moves a little with lip AUs but is the
// only stable point below the nose, without which scale along y is weakly determined.
#include <atomic>
#include <filesystem>
#include <string>
#include <vector>

#include "persona/core/progress.h"
#include "persona/mask/mask_topology.h"
#include "persona/prep/scan_result.h"
#include "persona/prep/work_folder.h"
#include "persona/scan/contour.h"

namespace persona {

struct PreprocessOptions {
  ContourOptions contour;
  int minRegistrationPoints = 4;          // .lm2/.lm3 pairs needed for the 2D→3D fit
  double maxRegistrationResidual = 0.02;  // normalised ε² above which the scan is rejected
  double maxMaskRms = 6.0;                // mm: K0 fit on the six stable points
  int maxHolesLeft = 0;                   // unfilled holes inside the hull tolerated
  // Tracked points that may lie outside the photo or off the scanned area without rejecting
  // the scan: the jaw line 0..16, which no classifier component uses (learn/components.h;
  // tests/engine/test_learn.cpp checks that none does). Tight real photos cut it (forehead to
  // chin, cheeks at the sides). Such points are moved onto the face contour along the ray
  // from the contour's centroid, and mask vertices derived from them follow (ScanResult::
  // contourFallback); the flags "unused_landmarks_outside_image" and
  // "unused_landmarks_off_grid" report them. Every other point outside stays a rejection.
  std::vector<int> unusedPoints = defaultUnusedPoints();
  static std::vector<int> defaultUnusedPoints();
  // Points a component uses (every other point) just beyond the photo's edge or the scanned
  // area, by at most this fraction of the outer-eye-corner distance (36–45, of the same
  // points: pixels for the photo, mm for the grid), do not reject the scan either: a tracker
  // errs by more than that (face-api: a median 8.8 % at the outer brow ends on synthetic
  // photos), so such a point is as likely the tracker's error as the photo's cut. They keep
  // the position the tracker gave and the depth of the nearest measured cell, are left out of
  // the hole-filling hull like the jaw line, and are flagged "landmarks_just_outside_image" /
  // "landmarks_just_off_grid" (not severe). Farther out they reject the scan as before
  // (docs/method.md departure 22). 0: every such point rejects.
  double edgeMargin = 0.05;
  void check() const;  // InvalidArgument for impossible values
};

// A control mask registered to the standard mask K0 (thesis §4.1.4): the similarity
// (Procrustes, no reflection) that takes its six stable points onto K0's.
struct MaskRegistration {
  Similarity3 mask_from_scan;  // from the mask's own frame into the mask frame
  double rms = 0.0;            // mm in the mask frame, over the six stable points
  Points3 registered;          // every vertex of the mask, mask frame
};
// `mask` holds one 3D point per vertex of `topology` (vertex i < 68 is iBUG point i), in any
// frame in mm; InvalidArgument when it has fewer vertices than the stable points need.
MaskRegistration registerMaskToStandard(const Points3& mask,
                                        const MaskTopology& topology = MaskTopology::standard());

// The inputs of one scan, already read (tests and the studio build them in memory).
struct ScanInputs {
  ScanId id;
  BntGrid grid;
  Bosphorus2 lm2;
  Bosphorus3 lm3;
  Points2 pts;  // 68 iBUG points, image pixels
  int imageWidth = 0, imageHeight = 0;
  std::string bntFile, ptsFile, lm2File;  // for messages
};

// Reads a scan's five files. Throws IoError/FormatError naming the file and the fault: a file
// missing, truncated or malformed .bnt, bad .lm2/.lm3, a .pts without 68 points, an
// unreadable PNG.
ScanInputs readScanInputs(const ScanFiles& files);

class Preprocessor {
 public:
  explicit Preprocessor(PreprocessOptions options = {},
                        const MaskTopology& mask = MaskTopology::standard());
  const PreprocessOptions& options() const { return options_; }
  const MaskTopology& mask() const { return mask_; }

  // Throws Error subclasses for unusable input (see readScanInputs); quality problems become
  // flags in the result instead.
  ScanResult run(const ScanFiles& files, const ScanCorrection* correction = nullptr) const;
  ScanResult run(ScanInputs inputs, const ScanCorrection* correction = nullptr) const;

 private:
  PreprocessOptions options_;
  const MaskTopology& mask_;
};

// One scan of a batch.
struct PrepItem {
  std::string scan;
  enum class Outcome { Accepted, Rejected, Failed, NotRun } outcome = Outcome::NotRun;
  std::vector<QualityFlag> flags;  // rejected: the severe ones first
  std::string error;               // failed: one line naming the file and the fault
  double registrationRms = 0, registrationResidual = 0, maskRms = 0;
  int holesLeft = 0;
  std::vector<int> contourFallback;  // ScanResult::contourFallback
};

struct PrepSummary {
  std::vector<PrepItem> items;  // in listing order
  std::vector<SkippedScan> skipped;
  bool running = false;  // written before the first scan: "state": "running"
  bool cancelled = false;
  int count(PrepItem::Outcome o) const;
};

// Preprocesses one scan of a batch into the work folder: runs the preprocessor with the scan's
// correction (if 'corrections' has one), writes WORK/scans/<bsNNN>/<stem>.json and returns the
// batch item (accepted or rejected with its flags, the severe ones first). A scan that cannot
// be preprocessed comes back Failed with a one-line error naming the file, and its result file
// of an earlier run is removed, so the folder never shows a stale result for it. Cancelled
// propagates (the scan's files are then untouched). Used by preprocessDatabase and by the
// studio's re-run of one scan.
PrepItem preprocessScan(const ScanFiles& files, const WorkFolder& work,
                        const Preprocessor& preprocessor, const Corrections& corrections = {});

// Preprocesses every scan of the listing on 'threads' workers (0: all cores), writing
// WORK/scans/<bsNNN>/<stem>.json per scan and WORK/summary.json. summary.json is written
// (atomically) first with "state": "running" and last with "complete" or "cancelled", so a
// killed run leaves "running", never an earlier run's summary over new scan files. A scan's
// failure is recorded and the others go on (a stale result of a failed scan is removed).
// On Ctrl-C (progress cancelled) the scans done so far are kept, the results of an earlier
// run for the scans not run are removed, the summary says "cancelled" and Cancelled is
// thrown after it is written.
PrepSummary preprocessDatabase(const ScanListing& listing, const WorkFolder& work,
                               const Preprocessor& preprocessor,
                               const Corrections& corrections = {}, unsigned threads = 0,
                               const Progress& progress = {});

// The summary file's content (format "persona-prep-summary", version 1; "state" is
// "running", "cancelled" or "complete").
std::string serializePrepSummary(const PrepSummary& s);

}  // namespace persona
