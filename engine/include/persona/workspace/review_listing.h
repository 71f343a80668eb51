#pragma once
// What a review front end (the studio, a curation tool to come) shows per scan: the scans of a
// database joined with the preprocessing results of a work folder, and the review status a
// scan has from the workspace's edits. One home for both, so every front end lists and
// classifies scans the same way.
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "persona/core/progress.h"
#include "persona/prep/scan_result.h"
#include "persona/scan/bosphorus.h"
#include "persona/workspace/workspace.h"

namespace persona {

// A scan's review status, from its workspace edits: a decision (accept / reject) wins; else
// any corrected landmark or contour point makes it Corrected; else it is Automatic.
enum class ReviewStatus { Automatic, Corrected, Accepted, Rejected };
// "automatic", "corrected", "accepted", "rejected" (as the studio shows them).
std::string_view reviewStatusName(ReviewStatus s);
ReviewStatus reviewStatus(const ScanReview& review);
// Not decided yet by a person (Automatic or Corrected).
inline bool unreviewed(ReviewStatus s) {
  return s == ReviewStatus::Automatic || s == ReviewStatus::Corrected;
}

// One scan of the database with what preprocessing said of it (empty when the work folder has
// no readable result for it).
struct ReviewEntry {
  ScanFiles files;
  std::optional<double> registrationResidual;
  std::optional<ScanStatus> prep;
};

struct ReviewListing {
  std::vector<ReviewEntry> scans;    // the database's usable scans, sorted by id
  std::vector<SkippedScan> skipped;  // excluded categories and unparsable names
  std::vector<std::string> errors;   // unreadable result files, one line each naming it
  std::size_t preprocessed = 0;      // results read from the work folder
};

// Lists 'database' (IoError when it is not a folder) and joins every scan with its result in
// 'workFolder' (which may be empty or not exist yet: no results then). Unreadable result files
// are reported in 'errors' and the scan listed without a result. Progress: listing to 0.3,
// reading results to 1; cancellable.
ReviewListing listForReview(const std::filesystem::path& database,
                            const std::filesystem::path& workFolder, const Progress& progress = {});

}  // namespace persona
