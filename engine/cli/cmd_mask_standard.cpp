// persona mask-standard: (re)generates the standard control mask K0 of resources/masks/
// from a mean face (68 iBUG points in 3D). See resources/masks/README.md.
#include <filesystem>

#include "commands.h"
#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/core/text.h"
#include "persona/geometry/procrustes.h"
#include "persona/mask/mask_topology.h"
#include "persona/scan/bosphorus.h"

namespace persona::cli {

namespace {
struct Options {
  std::string meanFace;
  std::string truthDb;
  std::string out;
};

// 68 lines "x y z"; blank lines and '#' comments ignored.
Points3 readMeanFace(const std::filesystem::path& path) {
  const std::string content = readTextFile(path, kMaxLandmarkFileBytes);
  Points3 out;
  std::size_t begin = 0;
  long lineNo = 0;
  while (begin <= content.size()) {
    const std::size_t end = std::min(content.find('\n', begin), content.size());
    ++lineNo;
    const auto line = text::trim(std::string_view(content).substr(begin, end - begin));
    begin = end + 1;
    if (line.empty() || line[0] == '#') continue;
    const auto parts = text::splitBlanks(line);
    if (parts.size() != 3) throw FormatError("expected 'x y z'", path, lineNo);
    Point3 p;
    for (int k = 0; k < 3; ++k) {
      const auto v = text::toDouble(parts[k]);
      if (!v || !std::isfinite(*v)) throw FormatError("not a finite number", path, lineNo);
      p[k] = *v;
    }
    out.push_back(p);
  }
  if (out.size() != static_cast<std::size_t>(ibug::kCount))
    throw FormatError("expected 68 points, found " + std::to_string(out.size()), path);
  return out;
}

// The generator's mean neutral face: the noise-free truth landmarks of every neutral scan of
// a synthetic database, Procrustes-aligned (similarity) to their running mean three times,
// averaged, scaled back to the mean size and moved so that the nose tip has x = z = 0.
Points3 meanOfTruth(const std::filesystem::path& db, std::size_t& used) {
  std::vector<Points3> faces;
  const ScanListing listing = listScans(db);
  for (const auto& s : listing.scans) {
    if (s.id.category != Category::Neutral) continue;
    const std::filesystem::path truth = scanPathStem(db, s.id).string() + ".truth.json";
    const auto j = nlohmann::json::parse(readTextFile(truth), nullptr, false);
    if (j.is_discarded() || !j.contains("landmarks") || j["landmarks"].size() != 68)
      throw FormatError("not a synthetic truth file with 68 landmarks", truth);
    Points3 f;
    for (const auto& p : j["landmarks"])
      f.emplace_back(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
    faces.push_back(std::move(f));
  }
  if (faces.empty()) throw IoError("no neutral scan with a .truth.json file", db);
  auto centroidSize = [](const Points3& f) {
    Point3 c = Point3::Zero();
    for (const auto& p : f) c += p;
    c /= static_cast<double>(f.size());
    double s = 0;
    for (const auto& p : f) s += (p - c).squaredNorm();
    return std::sqrt(s);
  };
  double size = 0;
  for (const auto& f : faces) size += centroidSize(f) / static_cast<double>(faces.size());
  Points3 mean = faces.front();
  for (int iteration = 0; iteration < 3; ++iteration) {
    Points3 sum(68, Point3::Zero());
    for (const auto& f : faces) {
      const auto fit = procrustes(f, mean);
      for (int i = 0; i < 68; ++i)
        sum[i] += fit.to_from_from.apply(f[i]) / static_cast<double>(faces.size());
    }
    mean = sum;
  }
  const double k = size / centroidSize(mean);
  const Point3 nose = mean[ibug::kNoseTip];
  for (auto& p : mean) p = Point3((p.x() - nose.x()) * k, p.y() * k, (p.z() - nose.z()) * k);
  used = faces.size();
  return mean;
}

void writeMeanFace(const std::filesystem::path& path, const Points3& face,
                   const std::string& source) {
  std::string out = "# Mean neutral face: " + source +
                    "\n# 68 iBUG points, one per line: x y z in mm (x = subject's left, y up, z "
                    "towards the camera).\n";
  for (const auto& p : face)
    out += text::formatDouble(p.x()) + " " + text::formatDouble(p.y()) + " " +
           text::formatDouble(p.z()) + "\n";
  writeFileAtomic(path, out);
}

int run(Command& c, const Options& o) {
  Session session(c.common);
  if (o.meanFace.empty() == o.truthDb.empty())
    throw InvalidArgument("give exactly one of --mean-face and --truth");
  const std::filesystem::path dir(o.out);
  ensureDirectory(dir);
  Points3 face;
  if (!o.truthDb.empty()) {
    std::size_t used = 0;
    face = meanOfTruth(o.truthDb, used);
    writeMeanFace(dir / "mean_face_ibug68.txt", face,
                  "Procrustes mean of the truth landmarks of " + std::to_string(used) +
                      " neutral scans of a synthetic database (persona mask-standard --truth)");
    session.say("mean face of " + std::to_string(used) + " neutral scans -> " +
                (dir / "mean_face_ibug68.txt").string());
  } else {
    face = readMeanFace(o.meanFace);
  }
  const MaskTopology mask = buildStandardMask(face);
  mask.save(dir / "standard_mask.obj", dir / "standard_mask.json");
  int derived = 0;
  for (const auto& v : mask.vertices()) derived += v.derived() ? 1 : 0;
  session.say("standard mask: " + std::to_string(mask.vertexCount()) + " vertices (" +
              std::to_string(derived) + " derived), " + std::to_string(mask.triangles().size()) +
              " triangles -> " + (dir / "standard_mask.obj").string());
  session.emitJson({{"vertices", mask.vertexCount()},
                    {"derived", derived},
                    {"triangles", mask.triangles().size()},
                    {"mesh", (dir / "standard_mask.obj").string()},
                    {"labels", (dir / "standard_mask.json").string()}});
  return kOk;
}
}  // namespace

void registerMaskStandard(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands) {
  auto c = std::make_unique<Command>();
  auto o = std::make_shared<Options>();
  c->app = app.add_subcommand(
      "mask-standard",
      "Generate the standard control mask K0 (mesh + vertex labels) from a mean face");
  c->app->add_option("--mean-face", o->meanFace, "68 lines 'x y z' (mm, scan frame)")
      ->check(CLI::ExistingFile);
  c->app
      ->add_option("--truth", o->truthDb,
                   "Synthetic database: K0 from the mean of its neutral scans' truth landmarks "
                   "(also writes mean_face_ibug68.txt)")
      ->check(CLI::ExistingDirectory);
  c->app->add_option("--out", o->out, "Folder for standard_mask.obj and standard_mask.json")
      ->required();
  addCommonOptions(c->app, c->common);
  c->run = [o](Command& self) { return run(self, *o); };
  commands.push_back(std::move(c));
}

}  // namespace persona::cli
