#include "persona/prep/preprocessor.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>

#include "core/json_fields.h"
#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/core/image.h"
#include "persona/core/parallel.h"
#include "persona/core/pts.h"
#include "persona/core/text.h"
#include "persona/scan/depth_map.h"

namespace persona {

std::vector<int> PreprocessOptions::defaultUnusedPoints() {
  std::vector<int> v;
  for (int i = ibug::kJawFirst; i <= ibug::kJawLast; ++i) v.push_back(i);
  return v;
}

void PreprocessOptions::check() const {
  contour.check();
  for (int k : unusedPoints) {
    PERSONA_CHECK_OPTION(unusedPoints, k >= 0 && k < ibug::kCount, "must be iBUG indices 0..67");
    for (int s : MaskTopology::kStablePoints)
      PERSONA_CHECK_OPTION(unusedPoints, k != s, "must not hold a stable point");
  }
  PERSONA_CHECK_OPTION(minRegistrationPoints, minRegistrationPoints >= 3,
                       "must be at least 3 (a 2D similarity needs 2, 3 to check it)");
  PERSONA_CHECK_OPTION(maxRegistrationResidual,
                       maxRegistrationResidual > 0 && maxRegistrationResidual <= 1,
                       "must be in (0, 1]");
  PERSONA_CHECK_OPTION(maxMaskRms, maxMaskRms > 0, "must be positive");
  PERSONA_CHECK_OPTION(maxHolesLeft, maxHolesLeft >= 0, "must not be negative");
  PERSONA_CHECK_OPTION(edgeMargin, edgeMargin >= 0 && edgeMargin <= 0.25,
                       "must be in [0, 0.25] (a fraction of the outer-eye-corner distance)");
}

// ---------------------------------------------------------------- reading

namespace {
std::filesystem::path siblingOf(const ScanFiles& f, const char* ext) {
  for (const auto* p : {&f.bnt, &f.lm2, &f.lm3, &f.png, &f.pts})
    if (!p->empty()) return std::filesystem::path(*p).replace_extension(ext);
  return f.id.stem() + ext;
}
const std::filesystem::path& need(const ScanFiles& f, const std::filesystem::path& p,
                                  const char* ext, const char* what) {
  if (p.empty()) throw IoError(std::string("missing ") + what, siblingOf(f, ext));
  return p;
}
}  // namespace

ScanInputs readScanInputs(const ScanFiles& f) {
  ScanInputs in;
  in.id = f.id;
  in.bntFile = need(f, f.bnt, ".bnt", "depth grid (.bnt)").string();
  in.grid = readBnt(f.bnt);
  in.lm2File = need(f, f.lm2, ".lm2", "2D landmark file (.lm2)").string();
  in.lm2 = readLm2(f.lm2);
  in.lm3 = readLm3(need(f, f.lm3, ".lm3", "3D landmark file (.lm3)")).points;
  in.ptsFile =
      need(f, f.pts, ".pts", "iBUG landmark file (.pts; run a tracker or give a landmarks folder)")
          .string();
  in.pts = readPts(f.pts, ibug::kCount);
  readImageSize(need(f, f.png, ".png", "image (.png)"), in.imageWidth, in.imageHeight);
  return in;
}

// ---------------------------------------------------------------- one scan

MaskRegistration registerMaskToStandard(const Points3& mask, const MaskTopology& topology) {
  Points3 stableScan, stableK0;
  for (int k : MaskTopology::kStablePoints) {
    if (k >= static_cast<int>(mask.size()) || k >= topology.vertexCount())
      throw InvalidArgument("the mask lacks stable point " + std::to_string(k));
    stableScan.push_back(mask[k]);
    stableK0.push_back(topology.neutral()[k]);
  }
  const ProcrustesFit<3> fit = procrustes(stableScan, stableK0);
  MaskRegistration reg;
  reg.mask_from_scan = fit.to_from_from;
  reg.rms = fit.rms;
  reg.registered.reserve(mask.size());
  for (const auto& p : mask) reg.registered.push_back(reg.mask_from_scan.apply(p));
  return reg;
}

Preprocessor::Preprocessor(PreprocessOptions options, const MaskTopology& mask)
    : options_(std::move(options)), mask_(mask) {
  options_.check();
  for (int k : MaskTopology::kStablePoints)
    if (k >= mask_.vertexCount()) throw InvalidArgument("mask lacks a stable point");
}

ScanResult Preprocessor::run(const ScanFiles& files, const ScanCorrection* correction) const {
  return run(readScanInputs(files), correction);
}

namespace {
void flag(ScanResult& r, std::string code, std::string message, bool severe) {
  r.flags.push_back({std::move(code), std::move(message), severe});
}
// A grid the depth map cannot use (no measured cell, all on a line) is a fault of its file.
DepthMap depthMapOf(BntGrid grid, const std::string& file) {
  try {
    return DepthMap(std::move(grid));
  } catch (const InvalidArgument& e) {
    throw FormatError(e.message(), file);
  }
}
// Where the ray from the contour's centroid through p leaves the face contour (radius
// interpolated between the two nearest rays), when p lies beyond it; p itself otherwise.
Point2 ontoContour(const Points3& contour, const Point3& centroid, const Point2& p) {
  const int n = static_cast<int>(contour.size());
  const Point2 c = centroid.head<2>();
  const Point2 d = p - c;
  const double len = d.norm();
  if (n < 3 || len < 1e-9) return p;
  constexpr double kTwoPi = 6.283185307179586;
  double a = std::atan2(d.y(), d.x());
  if (a < 0) a += kTwoPi;
  const double t = a / (kTwoPi / n);
  const int k0 = static_cast<int>(std::floor(t)) % n, k1 = (k0 + 1) % n;
  const double f = t - std::floor(t);
  const double radius =
      (1 - f) * (contour[k0].head<2>() - c).norm() + f * (contour[k1].head<2>() - c).norm();
  return len <= radius ? p : Point2(c + d / len * radius);
}
bool contains(const std::vector<int>& v, int k) {
  return std::find(v.begin(), v.end(), k) != v.end();
}
// How far p lies outside the image (0 inside), in pixels.
double beyondImage(const Point2& p, int width, int height) {
  return std::max({0.0, -p.x(), -p.y(), p.x() - width, p.y() - height});
}
std::string listOf(const std::vector<int>& v) { return text::joinIntegers(v, ", ", 8); }
}  // namespace

// The steps of Preprocessor::run, in order; each fills its part of the result.
namespace {
// 1. 2D→3D registration: the .lm2 points, image y flipped, onto x, y of the .lm3 points.
void registerImageToScan(const ScanInputs& in, const PreprocessOptions& o, ScanResult& r) {
  Points2 from, to;
  for (int i = 0; i < bosphorus::kCount; ++i)
    if (in.lm2[i] && in.lm3[i]) {
      from.push_back(flipImageY(*in.lm2[i]));
      to.push_back(in.lm3[i]->head<2>());
    }
  r.registrationPoints = static_cast<int>(from.size());
  if (r.registrationPoints < o.minRegistrationPoints)
    throw FormatError("only " + std::to_string(from.size()) +
                          " landmarks in both .lm2 and .lm3 (need " +
                          std::to_string(o.minRegistrationPoints) + " to register)",
                      in.lm2File);
  const ProcrustesFit<2> reg = procrustes(from, to);
  r.scan_from_image = reg.to_from_from;
  r.registrationRms = reg.rms;
  r.registrationResidual = reg.normalizedResidual;
  if (reg.normalizedResidual > o.maxRegistrationResidual)
    flag(r, "registration_residual",
         "2D->3D registration residual " + std::to_string(reg.normalizedResidual) + " (rms " +
             std::to_string(reg.rms) + " mm) above " + std::to_string(o.maxRegistrationResidual),
         true);
}

// The tracked points in the scan frame (x, y) and what the later steps need to know of them.
struct TrackedInScan {
  Points2 xy;
  std::vector<int> unusedOutside;  // unused points (options.unusedPoints) outside the image
  std::vector<int> justOutside;    // used points outside it within options.edgeMargin
  std::vector<int> corrected;      // points a person corrected
};

// 2. Tracked points into the scan frame, then manual corrections. Points no component uses
// (the jaw line) may lie outside: only flagged (see unusedPoints).
TrackedInScan trackedPointsInScan(const ScanInputs& in, const ScanCorrection* correction,
                                  const PreprocessOptions& o, ScanResult& r) {
  r.landmarksImage = in.pts;
  TrackedInScan t;
  std::vector<int> outside;
  const double margin = o.edgeMargin * ibug::outerEyeDistance(in.pts);
  double farthest = 0;
  t.xy.resize(ibug::kCount);
  for (int i = 0; i < ibug::kCount; ++i) {
    const Point2& p = in.pts[i];
    const double beyond = beyondImage(p, in.imageWidth, in.imageHeight);
    if (beyond > 0 && contains(o.unusedPoints, i))
      t.unusedOutside.push_back(i);
    else if (beyond > 0 && beyond <= margin) {
      t.justOutside.push_back(i);
      farthest = std::max(farthest, beyond);
    } else if (beyond > 0)
      outside.push_back(i);
    t.xy[i] = r.scan_from_image.apply(flipImageY(p));
  }
  if (!outside.empty())
    flag(r, "landmarks_outside_image",
         std::to_string(outside.size()) + " tracked points outside the image: " + listOf(outside),
         true);
  if (!t.justOutside.empty())
    flag(r, "landmarks_just_outside_image",
         std::to_string(t.justOutside.size()) + " tracked points just outside the image (at most " +
             std::to_string(farthest) + " px, within " + std::to_string(margin) +
             "; kept, depth of the nearest measured cell): " + listOf(t.justOutside),
         false);
  if (!t.unusedOutside.empty())
    flag(r, "unused_landmarks_outside_image",
         std::to_string(t.unusedOutside.size()) +
             " tracked points that no component uses outside the image (kept within the face "
             "contour): " +
             listOf(t.unusedOutside),
         false);
  if (correction)
    for (const auto& [k, p] : correction->landmarks) {
      if (k < 0 || k >= ibug::kCount || !p.allFinite())
        throw InvalidArgument("correction of landmark " + std::to_string(k) + " is invalid",
                              in.id.stem());
      t.xy[k] = p;
      t.corrected.push_back(k);
      r.corrections.push_back("landmark " + std::to_string(k));
    }
  return t;
}

// 3. Hole filling inside the hull of the mask's 2D vertices, leaving out the points outside
// the photo (unused, or used and within the edge margin) and the vertices derived from them:
// filling out to them would fill the background beyond the scanned area, and the face contour
// would follow it.
void fillMaskHoles(DepthMap& map, const Points2& mask2, const MaskTopology& topology,
                   const TrackedInScan& t, const PreprocessOptions& o, ScanResult& r) {
  auto outsidePhoto = [&](int k) {
    return (contains(t.unusedOutside, k) || contains(t.justOutside, k)) &&
           !contains(t.corrected, k);
  };
  Points2 hull;
  for (int v = 0; v < topology.vertexCount(); ++v) {
    const MaskVertex& mv = topology.vertices()[v];
    bool leftOut = mv.ibug >= 0 && outsidePhoto(mv.ibug);
    for (const auto* terms : {&mv.x, &mv.y})
      for (const MaskTerm& term : *terms)
        leftOut = leftOut || (mv.derived() && outsidePhoto(term.ibug));
    if (!leftOut) hull.push_back(mask2[v]);
  }
  const HoleFillReport holes = map.fillHoles(hull);
  r.holesInHull = holes.holesInRegion;
  r.holesFilled = holes.filled;
  if (holes.left > o.maxHolesLeft)
    flag(r, "unfilled_holes",
         std::to_string(holes.left) + " holes inside the landmark hull could not be filled", true);
}

// The depth of the mask vertices (0..67 are the landmarks): a vertex off the grid keeps the
// depth of the nearest measured cell (listed in missingDepth).
void buildMask(const DepthMap& map, const Points2& mask2, const MaskTopology& topology,
               ScanResult& r) {
  r.missingDepth.clear();
  r.mask = topology.build3D(
      mask2, [&](const Point2& p) { return map.depthAt(p); }, &r.missingDepth);
  for (int k : r.missingDepth) r.mask[k].z() = map.nearestMeasuredDepth(mask2[k]);
  r.landmarks.assign(r.mask.begin(), r.mask.begin() + ibug::kCount);
}

// 4. Depth of the mask vertices. A tracked point off the grid has no measured depth at all:
// the scan is rejected, unless a measured cell lies within the edge margin (then it is only
// flagged; points just outside the photo were flagged in step 2, and reject the scan here
// too when no measured cell is that near). An unused point (the jaw
// line) off it is only flagged and moved onto the face contour in step 5b. Returns those
// unused points.
std::vector<int> maskDepth(const DepthMap& map, const Points2& mask2, const MaskTopology& topology,
                           const TrackedInScan& t, const PreprocessOptions& o, ScanResult& r) {
  buildMask(map, mask2, topology, r);
  const double margin = o.edgeMargin * ibug::outerEyeDistance(mask2);
  std::vector<int> trackedOff, justOff, unusedOff;
  for (int k : r.missingDepth) {
    if (k >= ibug::kCount) continue;
    if (contains(o.unusedPoints, k))
      unusedOff.push_back(k);
    else if (map.distanceToMeasured(mask2[k]) > margin)
      trackedOff.push_back(k);  // also a point just outside the photo: its depth would be far
    else if (!contains(t.justOutside, k))  // those were flagged in step 2
      justOff.push_back(k);
  }
  if (!justOff.empty())
    flag(r, "landmarks_just_off_grid",
         std::to_string(justOff.size()) +
             " tracked points just off the grid (a measured cell within " + std::to_string(margin) +
             " mm; its depth used): " + listOf(justOff),
         false);
  if (!trackedOff.empty())
    flag(r, "landmarks_off_grid",
         std::to_string(trackedOff.size()) +
             " tracked points off the grid (depth of the nearest measured cell used): " +
             listOf(trackedOff),
         true);
  if (!unusedOff.empty())
    flag(r, "unused_landmarks_off_grid",
         std::to_string(unusedOff.size()) +
             " tracked points that no component uses off the grid (kept within the face "
             "contour): " +
             listOf(unusedOff),
         false);
  return unusedOff;
}

// 5. Face contour, then manual corrections of its points. Whether there is one.
bool faceContour(const DepthMap& map, const ScanInputs& in, const ScanCorrection* correction,
                 const PreprocessOptions& o, ScanResult& r) {
  const double zBrow = 0.5 * (r.landmarks[17].z() + r.landmarks[26].z());
  FaceContour contour;
  if (std::isfinite(r.landmarks[ibug::kNoseTip].z()) && std::isfinite(zBrow))
    contour = estimateContour(map, r.landmarks[ibug::kNoseTip], zBrow, o.contour);
  else
    contour.failure = "nose tip or outer brows have no depth";
  r.contourCentroid = contour.centroid;
  r.contour = contour.points;
  if (correction && !correction->contour.empty()) {
    if (r.contour.size() != static_cast<std::size_t>(o.contour.rays))
      r.contour.assign(o.contour.rays, Point3::Constant(std::numeric_limits<double>::quiet_NaN()));
    for (const auto& [k, p] : correction->contour) {
      if (k < 0 || k >= o.contour.rays || !p.allFinite())
        throw InvalidArgument("correction of contour point " + std::to_string(k) + " is invalid",
                              in.id.stem());
      const auto z = map.depthAt(p);
      r.contour[k] = Point3(p.x(), p.y(), z ? *z : std::numeric_limits<double>::quiet_NaN());
      r.corrections.push_back("contour " + std::to_string(k));
    }
    contour.ok = std::all_of(r.contour.begin(), r.contour.end(),
                             [](const Point3& p) { return p.allFinite(); });
    if (!contour.ok) contour.failure = "corrected contour still has points without depth";
  }
  if (!contour.ok) {
    flag(r, "contour_failed", "face contour: " + contour.failure, true);
    r.contour.clear();
  }
  return contour.ok;
}

// 5b. The fallback for unused points outside the photo or off the grid: onto the face
// contour along the ray from its centroid (when beyond it), and the mask rebuilt so that the
// vertices derived from them (temples, cheeks, chin) follow. Manually corrected points stay.
// Then the derived vertices still off the grid are reported.
void contourFallback(const DepthMap& map, const MaskTopology& topology, TrackedInScan& t,
                     const std::vector<int>& unusedOff, bool haveContour,
                     const PreprocessOptions& o, ScanResult& r) {
  if (haveContour) {
    bool moved = false;
    for (int k : o.unusedPoints)
      if ((contains(t.unusedOutside, k) || contains(unusedOff, k)) && !contains(t.corrected, k)) {
        const Point2 q = ontoContour(r.contour, r.contourCentroid, t.xy[k]);
        moved = moved || q != t.xy[k];
        t.xy[k] = q;
        r.contourFallback.push_back(k);
      }
    std::sort(r.contourFallback.begin(), r.contourFallback.end());
    if (moved) buildMask(map, topology.derive2D(t.xy), topology, r);
  }
  // A derived vertex off the grid (a forehead or temple beyond the scanned area) keeps the
  // depth of the nearest measured cell and is only reported.
  std::vector<int> derivedOff;
  for (int k : r.missingDepth)
    if (k >= ibug::kCount) derivedOff.push_back(k);
  if (!derivedOff.empty())
    flag(r, "mask_vertices_off_grid",
         std::to_string(derivedOff.size()) +
             " derived mask vertices off the grid (depth of the nearest measured cell used): " +
             listOf(derivedOff),
         false);
}

// 6. Registration to K0 on the six stable points.
void registerToStandard(const MaskTopology& topology, const PreprocessOptions& o, ScanResult& r) {
  MaskRegistration reg = registerMaskToStandard(r.mask, topology);
  r.mask_from_scan = reg.mask_from_scan;
  r.maskRms = reg.rms;
  r.maskRegistered = std::move(reg.registered);
  if (reg.rms > o.maxMaskRms)
    flag(r, "mask_registration",
         "stable points fit K0 with rms " + std::to_string(reg.rms) + " mm (above " +
             std::to_string(o.maxMaskRms) + ")",
         true);
}

// 7. The verdict: rejected on any severe flag; a person's decision overrides it.
void decide(const ScanCorrection* correction, ScanResult& r) {
  bool severe = false;
  for (const auto& f : r.flags) severe = severe || f.severe;
  r.status = severe ? ScanStatus::Rejected : ScanStatus::Accepted;
  if (correction && correction->accepted) {
    if (*correction->accepted) {
      r.status = ScanStatus::Accepted;
      r.corrections.push_back("accepted");
    } else {
      r.status = ScanStatus::Rejected;
      flag(r, "manual_reject",
           correction->reason.empty() ? "rejected by a person" : correction->reason, true);
      r.corrections.push_back("rejected");
    }
  }
}
}  // namespace

ScanResult Preprocessor::run(ScanInputs in, const ScanCorrection* correction) const {
  ScanResult r;
  r.id = in.id;
  r.className = in.id.className();
  if (in.pts.size() != static_cast<std::size_t>(ibug::kCount))
    throw FormatError("expected 68 points, found " + std::to_string(in.pts.size()), in.ptsFile);
  registerImageToScan(in, options_, r);
  TrackedInScan tracked = trackedPointsInScan(in, correction, options_, r);
  DepthMap map =
      depthMapOf(std::move(in.grid), in.bntFile.empty() ? in.id.stem() + ".bnt" : in.bntFile);
  const Points2 mask2 = mask_.derive2D(tracked.xy);
  fillMaskHoles(map, mask2, mask_, tracked, options_, r);
  const std::vector<int> unusedOff = maskDepth(map, mask2, mask_, tracked, options_, r);
  const bool haveContour = faceContour(map, in, correction, options_, r);
  contourFallback(map, mask_, tracked, unusedOff, haveContour, options_, r);
  registerToStandard(mask_, options_, r);
  decide(correction, r);
  return r;
}

// ---------------------------------------------------------------- batch

int PrepSummary::count(PrepItem::Outcome o) const {
  return static_cast<int>(
      std::count_if(items.begin(), items.end(), [o](const PrepItem& i) { return i.outcome == o; }));
}

std::string serializePrepSummary(const PrepSummary& s) {
  using nlohmann::json;
  json accepted = json::array(), rejected = json::array(), failed = json::array(),
       skipped = json::array(), notRun = json::array();
  for (const auto& i : s.items) {
    switch (i.outcome) {
      case PrepItem::Outcome::Accepted: {
        json a = {{"scan", i.scan},
                  {"registration_rms", i.registrationRms},
                  {"registration_residual", i.registrationResidual},
                  {"mask_rms", i.maskRms}};
        // Flags that do not reject (unused points outside the photo, derived vertices off
        // the grid) are listed so that a real database's quirks stay visible.
        json notes = json::array();
        for (const auto& f : i.flags) notes.push_back({{"code", f.code}, {"message", f.message}});
        if (!notes.empty()) a["flags"] = notes;
        accepted.push_back(std::move(a));
        break;
      }
      case PrepItem::Outcome::Rejected: {
        json reasons = json::array();
        for (const auto& f : i.flags)
          if (f.severe) reasons.push_back({{"code", f.code}, {"message", f.message}});
        rejected.push_back({{"scan", i.scan},
                            {"reasons", reasons},
                            {"registration_rms", i.registrationRms},
                            {"registration_residual", i.registrationResidual},
                            {"mask_rms", i.maskRms}});
        break;
      }
      case PrepItem::Outcome::Failed:
        failed.push_back({{"scan", i.scan}, {"error", i.error}});
        break;
      case PrepItem::Outcome::NotRun:
        notRun.push_back(i.scan);
        break;
    }
  }
  // How often each unused point (the jaw line) lay outside the photo or off the grid.
  std::map<std::string, int> fallbackPoints;
  int fallbackScans = 0;
  for (const auto& i : s.items) {
    if (!i.contourFallback.empty()) ++fallbackScans;
    for (int k : i.contourFallback) ++fallbackPoints[std::to_string(k)];
  }
  // How many accepted scans carry each flag that does not reject (the warnings).
  std::map<std::string, int> warnings;
  for (const auto& i : s.items)
    if (i.outcome == PrepItem::Outcome::Accepted)
      for (const auto& f : i.flags)
        if (!f.severe) ++warnings[f.code];
  for (const auto& k : s.skipped)
    skipped.push_back({{"scan", k.stem}, {"file", k.file.string()}, {"reason", k.reason}});
  const json j = {{"format", "persona-prep-summary"},
                  {"version", 1},
                  {"state", s.running     ? "running"
                            : s.cancelled ? "cancelled"
                                          : "complete"},
                  {"cancelled", s.cancelled},
                  {"counts",
                   {{"scans", s.items.size()},
                    {"accepted", accepted.size()},
                    {"rejected", rejected.size()},
                    {"failed", failed.size()},
                    {"skipped", skipped.size()},
                    {"not_run", notRun.size()}}},
                  {"contour_fallback", {{"scans", fallbackScans}, {"points", fallbackPoints}}},
                  {"warnings", warnings},
                  {"accepted", accepted},
                  {"rejected", rejected},
                  {"failed", failed},
                  {"skipped", skipped},
                  {"not_run", notRun}};
  return detail::dumpJson(j, 1) + "\n";
}

PrepItem preprocessScan(const ScanFiles& files, const WorkFolder& work,
                        const Preprocessor& preprocessor, const Corrections& corrections) {
  PrepItem item;
  item.scan = files.id.stem();
  const auto resultFile = work.scanFile(files.id);
  try {
    const auto c = corrections.find(item.scan);
    const ScanResult r = preprocessor.run(files, c == corrections.end() ? nullptr : &c->second);
    writeScanResult(resultFile, r);
    item.outcome = r.status == ScanStatus::Accepted ? PrepItem::Outcome::Accepted
                                                    : PrepItem::Outcome::Rejected;
    item.flags = r.flags;
    std::stable_partition(item.flags.begin(), item.flags.end(),
                          [](const QualityFlag& f) { return f.severe; });
    item.registrationRms = r.registrationRms;
    item.registrationResidual = r.registrationResidual;
    item.maskRms = r.maskRms;
    item.holesLeft = r.holesInHull - r.holesFilled;
    item.contourFallback = r.contourFallback;
    return item;
  } catch (const Cancelled&) {
    throw;
  } catch (const Error& e) {
    item.error = e.what();
  } catch (const std::exception& e) {
    item.error = item.scan + ": internal error: " + e.what();
  }
  item.outcome = PrepItem::Outcome::Failed;
  std::error_code ec;
  std::filesystem::remove(resultFile, ec);  // no stale result of an earlier run
  return item;
}

PrepSummary preprocessDatabase(const ScanListing& listing, const WorkFolder& work,
                               const Preprocessor& preprocessor, const Corrections& corrections,
                               unsigned threads, const Progress& progress) {
  PrepSummary summary;
  summary.skipped = listing.skipped;
  summary.items.resize(listing.scans.size());
  for (std::size_t k = 0; k < listing.scans.size(); ++k)
    summary.items[k].scan = listing.scans[k].id.stem();
  // First "running": whoever reads the folder while (or after) this run is killed knows
  // that the scan files are not one finished run.
  ensureDirectory(work.root());
  summary.running = true;
  writeFileAtomic(work.summaryFile(), serializePrepSummary(summary));
  summary.running = false;
  std::atomic<std::size_t> done{0};
  const std::size_t n = listing.scans.size();
  parallelFor(
      n,
      [&](std::size_t k) {
        const ScanFiles& files = listing.scans[k];
        PrepItem& item = summary.items[k];
        if (progress.cancelled()) return;  // keep what is done; the rest stays "not run"
        try {
          item = preprocessScan(files, work, preprocessor, corrections);
        } catch (const Cancelled&) {
          return;
        }
        progress.report(static_cast<double>(++done) / static_cast<double>(n), item.scan);
      },
      threads);
  summary.cancelled = progress.cancelled();
  // A scan not run keeps no result of an earlier run: the folder holds this run only.
  for (std::size_t k = 0; k < n; ++k)
    if (summary.items[k].outcome == PrepItem::Outcome::NotRun) {
      std::error_code ec;
      std::filesystem::remove(work.scanFile(listing.scans[k].id), ec);
    }
  writeFileAtomic(work.summaryFile(), serializePrepSummary(summary));
  if (summary.cancelled) throw Cancelled();
  return summary;
}

}  // namespace persona
