#include "persona/workspace/review_listing.h"

#include <map>

#include "persona/core/error.h"
#include "persona/prep/work_folder.h"

namespace persona {

std::string_view reviewStatusName(ReviewStatus s) {
  switch (s) {
    case ReviewStatus::Automatic:
      return "automatic";
    case ReviewStatus::Corrected:
      return "corrected";
    case ReviewStatus::Accepted:
      return "accepted";
    case ReviewStatus::Rejected:
      return "rejected";
  }
  return "automatic";
}

ReviewStatus reviewStatus(const ScanReview& review) {
  if (review.accepted) return *review.accepted ? ReviewStatus::Accepted : ReviewStatus::Rejected;
  return review.corrected() ? ReviewStatus::Corrected : ReviewStatus::Automatic;
}

ReviewListing listForReview(const std::filesystem::path& database,
                            const std::filesystem::path& workFolder, const Progress& progress) {
  progress.report(0.0, "listing " + database.string());
  std::error_code ec;
  if (!std::filesystem::is_directory(database, ec))
    throw IoError("no such scan database folder", database);
  ScanListing scans = listScans(database);
  progress.throwIfCancelled();
  progress.report(0.3, "reading preprocessing results");
  std::map<std::string, ScanResult> results;
  ReviewListing out;
  if (!workFolder.empty() && std::filesystem::is_directory(workFolder, ec))
    for (auto& r : WorkFolder(workFolder).loadAll(&out.errors, progress.sub(0.3, 1.0)))
      results.emplace(r.id.stem(), std::move(r));
  out.preprocessed = results.size();
  out.skipped = std::move(scans.skipped);
  out.scans.reserve(scans.scans.size());
  for (auto& f : scans.scans) {
    ReviewEntry e;
    if (const auto it = results.find(f.id.stem()); it != results.end()) {
      e.registrationResidual = it->second.registrationResidual;
      e.prep = it->second.status;
    }
    e.files = std::move(f);
    out.scans.push_back(std::move(e));
  }
  return out;
}

}  // namespace persona
