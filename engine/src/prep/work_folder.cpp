#include "persona/prep/work_folder.h"

#include <algorithm>
#include <nlohmann/json.hpp>

#include "core/json_fields.h"
#include "persona/core/error.h"
#include "persona/core/files.h"

namespace persona {

using nlohmann::json;

std::string_view toString(ScanStatus s) {
  return s == ScanStatus::Accepted ? "accepted" : "rejected";
}

namespace {
constexpr const char* kFormat = "persona-prep";

template <int D>
json vec(const Eigen::Matrix<double, D, 1>& p) {
  json a = json::array();
  for (int k = 0; k < D; ++k) a.push_back(p[k]);
  return a;
}
template <typename Points>
json points(const Points& ps) {
  json a = json::array();
  for (const auto& p : ps) a.push_back(vec(p));
  return a;
}
template <int D>
json similarity(const Similarity<D>& t) {
  json r = json::array();
  for (int i = 0; i < D; ++i)
    for (int j = 0; j < D; ++j) r.push_back(t.rotation(i, j));
  return {{"scale", t.scale}, {"rotation", r}, {"translation", vec<D>(t.translation)}};
}

// Reading with the field path in every error (shared helpers), plus the geometric shapes.
struct Reader : detail::JsonFields {
  template <int D>
  Similarity<D> transform(const json& j, const std::string& field) const {
    Similarity<D> t;
    t.scale = number(at(j, "scale", field + "."), field + ".scale");
    const json& r = at(j, "rotation", field + ".");
    if (!r.is_array() || r.size() != D * D) fail(field + ".rotation", "wrong size");
    for (int i = 0; i < D; ++i)
      for (int k = 0; k < D; ++k) t.rotation(i, k) = number(r[i * D + k], field + ".rotation");
    t.translation = vector<D>(at(j, "translation", field + "."), field + ".translation");
    return t;
  }
};
}  // namespace

std::string serializeScanResult(const ScanResult& r) {
  json flags = json::array();
  for (const auto& f : r.flags)
    flags.push_back({{"code", f.code}, {"message", f.message}, {"severe", f.severe}});
  json j = {
      {"format", kFormat},
      {"version", ScanResult::kFormatVersion},
      {"scan", r.id.stem()},
      {"class", r.className},
      {"status", toString(r.status)},
      {"flags", flags},
      {"registration",
       {{"points", r.registrationPoints},
        {"rms", r.registrationRms},
        {"residual", r.registrationResidual},
        {"scan_from_image", similarity<2>(r.scan_from_image)}}},
      {"landmarks_image", points(r.landmarksImage)},
      {"landmarks", points(r.landmarks)},
      {"contour", points(r.contour)},
      {"contour_centroid", vec<3>(r.contourCentroid)},
      {"mask", points(r.mask)},
      {"mask_registered", points(r.maskRegistered)},
      {"missing_depth", r.missingDepth},
      {"contour_fallback", r.contourFallback},
      {"mask_from_scan", similarity<3>(r.mask_from_scan)},
      {"mask_rms", r.maskRms},
      {"holes", {{"in_hull", r.holesInHull}, {"filled", r.holesFilled}}},
      {"corrections", r.corrections},
  };
  return detail::dumpJson(j, 1) + "\n";
}

namespace {
ScanResult parseScanResultBody(const std::string& text, const std::string& file) {
  const json j = detail::parseJson(text, file);
  const Reader rd{{file}};
  if (!j.is_object() || j.value("format", "") != kFormat)
    throw FormatError("not a preprocessing result (format is not 'persona-prep')", file);
  const int version = rd.integer(rd.at(j, "version", ""), "version", 1);
  if (version > ScanResult::kFormatVersion)
    throw VersionError("written by a newer version (format version " + std::to_string(version) +
                           ", this software reads up to " +
                           std::to_string(ScanResult::kFormatVersion) + ")",
                       file, -1, "version");
  ScanResult r;
  const json& scan = rd.at(j, "scan", "");
  if (!scan.is_string()) rd.fail("scan", "not a string");
  r.id = ScanId::parse(scan.get<std::string>(), file);
  const json& cls = rd.at(j, "class", "");
  if (!cls.is_string()) rd.fail("class", "not a string");
  r.className = cls.get<std::string>();
  const json& status = rd.at(j, "status", "");
  if (status == "accepted")
    r.status = ScanStatus::Accepted;
  else if (status == "rejected")
    r.status = ScanStatus::Rejected;
  else
    rd.fail("status", "must be 'accepted' or 'rejected'");
  for (const auto& f : rd.at(j, "flags", "")) {
    if (!f.is_object()) rd.fail("flags", "entries must be objects");
    r.flags.push_back({f.value("code", ""), f.value("message", ""), f.value("severe", false)});
  }
  const json& reg = rd.at(j, "registration", "");
  r.registrationPoints =
      rd.integer(rd.at(reg, "points", "registration."), "registration.points", 0);
  r.registrationRms = rd.number(rd.at(reg, "rms", "registration."), "registration.rms");
  r.registrationResidual =
      rd.number(rd.at(reg, "residual", "registration."), "registration.residual");
  r.scan_from_image = rd.transform<2>(rd.at(reg, "scan_from_image", "registration."),
                                      "registration.scan_from_image");
  r.landmarksImage = rd.pointList<2, Points2>(rd.at(j, "landmarks_image", ""), "landmarks_image");
  r.landmarks = rd.pointList<3, Points3>(rd.at(j, "landmarks", ""), "landmarks");
  r.contour = rd.pointList<3, Points3>(rd.at(j, "contour", ""), "contour");
  r.contourCentroid = rd.vector<3>(rd.at(j, "contour_centroid", ""), "contour_centroid");
  r.mask = rd.pointList<3, Points3>(rd.at(j, "mask", ""), "mask");
  r.maskRegistered = rd.pointList<3, Points3>(rd.at(j, "mask_registered", ""), "mask_registered");
  if (j.contains("missing_depth")) {  // added in version 1 files from the start of prep
    for (const auto& k : j["missing_depth"]) {
      r.missingDepth.push_back(rd.integer(k, "missing_depth", 0));
    }
  }
  if (j.contains("contour_fallback"))  // written since prep accepts real scans
    for (const auto& k : j["contour_fallback"])
      r.contourFallback.push_back(rd.integer(k, "contour_fallback", 0, ibug::kCount - 1));
  r.mask_from_scan = rd.transform<3>(rd.at(j, "mask_from_scan", ""), "mask_from_scan");
  r.maskRms = rd.number(rd.at(j, "mask_rms", ""), "mask_rms");
  const json& holes = rd.at(j, "holes", "");
  r.holesInHull = rd.integer(rd.at(holes, "in_hull", "holes."), "holes.in_hull", 0);
  r.holesFilled = rd.integer(rd.at(holes, "filled", "holes."), "holes.filled", 0);
  for (const auto& c : rd.at(j, "corrections", "")) {
    if (!c.is_string()) rd.fail("corrections", "entries must be strings");
    r.corrections.push_back(c.get<std::string>());
  }
  if (r.landmarks.size() != static_cast<std::size_t>(ibug::kCount) && !r.landmarks.empty())
    rd.fail("landmarks", "expected 68 points, found " + std::to_string(r.landmarks.size()));
  if (r.mask.size() != r.maskRegistered.size())
    rd.fail("mask_registered", "size differs from 'mask'");
  return r;
}
}  // namespace

ScanResult parseScanResult(const std::string& text, const std::string& file) {
  return detail::guardJson(file, [&] { return parseScanResultBody(text, file); });
}

ScanResult readScanResult(const std::filesystem::path& path) {
  return parseScanResult(readTextFile(path, kMaxModelFileBytes), path.string());
}

void writeScanResult(const std::filesystem::path& path, const ScanResult& r) {
  ensureDirectory(path.parent_path());
  writeFileAtomic(path, serializeScanResult(r));
}

std::string_view toString(WorkState s) {
  switch (s) {
    case WorkState::Missing:
      return "missing";
    case WorkState::Running:
      return "running";
    case WorkState::Cancelled:
      return "cancelled";
    case WorkState::Complete:
      return "complete";
  }
  return "missing";
}

WorkState WorkFolder::state() const {
  const auto file = summaryFile();
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) return WorkState::Missing;
  const std::string name = file.string();
  return detail::guardJson(name, [&] {
    const json j = detail::parseJson(readTextFile(file, kMaxModelFileBytes), name);
    if (!j.is_object() || j.value("format", "") != "persona-prep-summary")
      throw FormatError("not a preprocessing summary (format is not 'persona-prep-summary')", name);
    if (!j.contains("state"))
      return j.value("cancelled", false) ? WorkState::Cancelled : WorkState::Complete;
    const std::string s = detail::JsonFields{name}.string(j["state"], "state");
    if (s == "running") return WorkState::Running;
    if (s == "cancelled") return WorkState::Cancelled;
    if (s == "complete") return WorkState::Complete;
    throw FormatError("unknown state '" + s + "'", name, -1, "state");
  });
}

std::filesystem::path WorkFolder::scanFile(const ScanId& id) const {
  return root_ / "scans" / id.subjectName() / (id.stem() + ".json");
}

std::vector<ScanResult> WorkFolder::loadAll(std::vector<std::string>* errors,
                                            const Progress& progress) const {
  const auto dir = root_ / "scans";
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    throw IoError("not a preprocessing work folder (no scans/ folder)", root_);
  std::vector<std::filesystem::path> files;
  for (auto it = std::filesystem::recursive_directory_iterator(dir, ec);
       it != std::filesystem::recursive_directory_iterator(); it.increment(ec)) {
    if (ec) throw IoError("cannot list folder: " + ec.message(), dir);
    if (it->is_regular_file() && it->path().extension() == ".json") files.push_back(it->path());
  }
  std::sort(files.begin(), files.end());
  std::vector<ScanResult> out;
  out.reserve(files.size());
  for (std::size_t i = 0; i < files.size(); ++i) {
    progress.throwIfCancelled();
    try {
      out.push_back(readScanResult(files[i]));
    } catch (const Error& e) {
      if (!errors) throw;
      errors->push_back(e.what());
    }
    progress.report(static_cast<double>(i + 1) / files.size(), files[i].filename().string());
  }
  std::sort(out.begin(), out.end(),
            [](const ScanResult& a, const ScanResult& b) { return a.id < b.id; });
  return out;
}

}  // namespace persona
