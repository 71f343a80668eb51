#include "persona/synth/generator.h"

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <mutex>
#include <nlohmann/json.hpp>

#include "actions.h"
#include "core/json_fields.h"
#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/core/parallel.h"
#include "persona/core/pts.h"
#include "persona/core/random.h"
#include "persona/core/text.h"
#include "persona/core/version.h"
#include "render.h"
#include "subject.h"

namespace persona {

using synth::SubjectModel;

std::string_view toString(SynthCrop c) { return c == SynthCrop::Bosphorus ? "bosphorus" : "wide"; }

SynthCrop synthCropFromString(std::string_view s) {
  if (s == "bosphorus") return SynthCrop::Bosphorus;
  if (s == "wide") return SynthCrop::Wide;
  throw InvalidArgument("unknown crop '" + std::string(s) + "' (expected bosphorus or wide)", {},
                        -1, "--crop");
}

std::filesystem::path truthFileOf(const ScanFiles& scan) {
  const std::filesystem::path& any = !scan.bnt.empty()   ? scan.bnt
                                     : !scan.png.empty() ? scan.png
                                                         : scan.lm2;
  if (any.empty()) return {};
  return std::filesystem::path(any).replace_extension(".truth.json");
}

Points2 readTruthImageLandmarks(const std::filesystem::path& truthFile) {
  const std::string file = truthFile.string();
  const nlohmann::json j = detail::parseJson(readTextFile(truthFile, kMaxModelFileBytes), file);
  const detail::JsonFields rd{file};
  if (!j.is_object() || j.value("format", "") != "persona-synth-truth")
    throw FormatError("not a synthetic scan truth file (format is not 'persona-synth-truth')",
                      file);
  return rd.pointList<2, Points2>(rd.at(j, "landmarks_image", ""), "landmarks_image", ibug::kCount);
}

void SynthOptions::check() const {
  PERSONA_CHECK_OPTION(headRotation, headRotation >= 0 && headRotation <= 15, "must be 0..15 deg");
  PERSONA_CHECK_OPTION(depthNoise, depthNoise >= 0 && depthNoise <= 2, "must be 0..2 mm");
  PERSONA_CHECK_OPTION(subjects, subjects >= 1 && subjects <= 999, "must be 1..999");
  PERSONA_CHECK_OPTION(ptsNoise, ptsNoise >= 0 && std::isfinite(ptsNoise), "must be >= 0");
  PERSONA_CHECK_OPTION(handNoise2D, handNoise2D >= 0 && std::isfinite(handNoise2D), "must be >= 0");
  PERSONA_CHECK_OPTION(handNoise3D, handNoise3D >= 0 && std::isfinite(handNoise3D), "must be >= 0");
  PERSONA_CHECK_OPTION(cellSize, cellSize >= 0.4 && cellSize <= 3.0, "must be 0.4..3 mm");
  PERSONA_CHECK_OPTION(imageWidth, imageWidth >= 200 && imageWidth <= 4000, "must be 200..4000");
  PERSONA_CHECK_OPTION(imageHeight, imageHeight >= 200 && imageHeight <= 4000, "must be 200..4000");
  PERSONA_CHECK_OPTION(dropoutRate, dropoutRate >= 0 && dropoutRate < 0.5, "must be in [0, 0.5)");
  PERSONA_CHECK_OPTION(missingLandmarkRate, missingLandmarkRate >= 0 && missingLandmarkRate <= 1,
                       "must be in [0, 1]");
  PERSONA_CHECK_OPTION(pngCompression, pngCompression >= 0 && pngCompression <= 9, "must be 0..9");
}

std::vector<ScanId> scanPlan(int subject, const SynthOptions& options) {
  std::vector<ScanId> plan;
  auto add = [&](Category c, const std::string& code, int replica = 0) {
    ScanId id;
    id.subject = subject;
    id.category = c;
    id.code = code;
    id.replica = replica;
    plan.push_back(id);
  };
  add(Category::Neutral, "N", 0);
  add(Category::Neutral, "N", 1);
  for (const auto& cls : expressionClasses())
    if (cls.category != Category::Neutral) add(cls.category, cls.code);
  add(Category::CombinedAU, "A22A25");
  add(Category::CombinedAU, "A26A12lw");
  if (options.excludedScans) {
    add(Category::Yaw, "R10");
    add(Category::Occlusion, "EYE");
  }
  return plan;
}

namespace {
synth::Identity identityOf(const SynthOptions& o, int subject) {
  return synth::subjectIdentity(o.seed, subject);
}

SyntheticScan makeScan(const SynthOptions& o, const SubjectModel& model, const ScanId& id) {
  Rng rng(deriveSeed(o.seed, {static_cast<std::uint64_t>(id.subject), text::fnv1a64(id.stem())}));
  SyntheticScan out;
  out.id = id;
  const synth::Activation act = synth::sampleActivation(id, model.rig().identity(), rng);
  out.actions = synth::describe(act);

  SubjectModel::Pose pose;
  if (id.category == Category::Yaw) {
    const double deg = std::stod(id.code.substr(1));
    pose = synth::headPose(id.code[0] == 'L' ? -deg : deg, 0, 0);
  } else if (o.headRotation > 0) {  // nobody sits perfectly straight (drawn only when asked)
    const double yaw = normal(rng, 0, o.headRotation), pitch = normal(rng, 0, o.headRotation),
                 roll = normal(rng, 0, 0.6 * o.headRotation);
    pose = synth::headPose(yaw, pitch, roll);
  }
  pose.occludeEye = id.category == Category::Occlusion;
  SubjectModel::Camera camera =
      o.crop == SynthCrop::Bosphorus
          ? synth::sampleBosphorusCamera(o.imageWidth, o.imageHeight, model.rig().identity().scale,
                                         rng)
          : synth::sampleCamera(o.imageWidth, o.imageHeight, rng);
  if (o.crop == SynthCrop::Bosphorus) {
    const auto& brow = model.rig().bosphorus();
    synth::keepBrowsInside(camera,
                           model.pose(act, pose, brow[bosphorus::OuterLeftEyebrow].x(),
                                      brow[bosphorus::OuterLeftEyebrow].y()),
                           model.pose(act, pose, brow[bosphorus::OuterRightEyebrow].x(),
                                      brow[bosphorus::OuterRightEyebrow].y()),
                           o.imageWidth);
  }

  synth::RenderSettings settings;
  settings.cellSize = o.cellSize;
  settings.imageWidth = o.imageWidth;
  settings.imageHeight = o.imageHeight;
  settings.dropoutRate = o.dropoutRate;
  settings.depthNoise = o.depthNoise;
  settings.holesOutsidePhoto = o.crop == SynthCrop::Bosphorus;
  model.render(act, pose, camera, settings, rng, out.grid, out.image);
  out.grid.imageName = id.stem() + ".png";

  // Ground truth landmarks on the deformed, posed surface.
  const auto& rig = model.rig();
  for (const auto& p : rig.ibug()) {
    const Eigen::Vector3d q = model.pose(act, pose, p.x(), p.y());
    out.truthLandmarks.push_back(q);
    out.truthImage.push_back(camera.project(q));
  }
  for (const auto& p : rig.bosphorus())
    out.truthBosphorus.push_back(model.pose(act, pose, p.x(), p.y()));

  // What a tracker reports, and what annotators clicked.
  for (const auto& p : out.truthImage)
    out.pts.emplace_back(p.x() + normal(rng, 0, o.ptsNoise), p.y() + normal(rng, 0, o.ptsNoise));
  for (int i = 0; i < bosphorus::kCount; ++i) {
    const Eigen::Vector3d& q = out.truthBosphorus[i];
    const Eigen::Vector2d px = camera.project(q);
    out.lm2[i] =
        Point2(px.x() + normal(rng, 0, o.handNoise2D), px.y() + normal(rng, 0, o.handNoise2D));
    out.lm3.points[i] =
        Point3(q.x() + normal(rng, 0, o.handNoise3D), q.y() + normal(rng, 0, o.handNoise3D),
               q.z() + normal(rng, 0, o.handNoise3D));
  }
  // Some files lack labels (real files have 0..22 of them).
  if (uniform01(rng) < o.missingLandmarkRate) {
    const int drop = 1 + static_cast<int>(uniform01(rng) * 3);
    for (int k = 0; k < drop; ++k) out.lm2[static_cast<int>(uniform01(rng) * 22) % 22].reset();
  }
  if (uniform01(rng) < o.missingLandmarkRate) {
    const int drop = 1 + static_cast<int>(uniform01(rng) * 3);
    for (int k = 0; k < drop; ++k)
      out.lm3.points[static_cast<int>(uniform01(rng) * 22) % 22].reset();
  }
  if (uniform01(rng) < 0.1) out.lm3.info = "synthetic scan " + id.stem() + "\nlandmarks checked";
  return out;
}

nlohmann::json truthJson(const SyntheticScan& s) {
  auto list2 = [](const Points2& ps) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& p : ps) a.push_back({p.x(), p.y()});
    return a;
  };
  auto list3 = [](const Points3& ps) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& p : ps) a.push_back({p.x(), p.y(), p.z()});
    return a;
  };
  return {{"format", "persona-synth-truth"},
          {"version", 1},
          {"scan", s.id.stem()},
          {"class", s.id.className()},
          {"subject", s.id.subject},
          {"landmarks_image", list2(s.truthImage)},
          {"landmarks", list3(s.truthLandmarks)},
          {"bosphorus", list3(s.truthBosphorus)},
          {"actions", s.actions}};
}

void writeScan(const std::filesystem::path& dir, const SynthOptions& o, const SyntheticScan& s) {
  const auto stem = scanPathStem(dir, s.id);
  ensureDirectory(stem.parent_path());
  auto with = [&](const char* ext) { return std::filesystem::path(stem.string() + ext); };
  writeBnt(with(".bnt"), s.grid);
  writePng(with(".png"), s.image, o.pngCompression);
  writeFileAtomic(with(".lm2"), formatLm2(s.lm2));
  writeFileAtomic(with(".lm3"), formatLm3(s.lm3));
  writePts(with(".pts"), s.pts);
  writeFileAtomic(with(".truth.json"), truthJson(s).dump(1) + "\n");
}
}  // namespace

SyntheticScan generateScan(const SynthOptions& options, const ScanId& id) {
  options.check();
  const SubjectModel model(identityOf(options, id.subject));
  return makeScan(options, model, id);
}

SynthSummary generateDatabase(const std::filesystem::path& dir, const SynthOptions& o,
                              const Progress& progress) {
  o.check();
  const auto start = std::chrono::steady_clock::now();
  ensureDirectory(dir);
  struct Job {
    int subject;
    ScanId id;
  };
  std::vector<Job> jobs;
  for (int s = 0; s < o.subjects; ++s)
    for (const auto& id : scanPlan(s, o)) jobs.push_back({s, id});

  // Subject models are shared by the scans of a subject; built once, on first use.
  std::vector<std::shared_ptr<const SubjectModel>> models(o.subjects);
  std::vector<std::once_flag> built(o.subjects);
  std::atomic<int> done{0};
  parallelFor(
      jobs.size(),
      [&](std::size_t i) {
        progress.throwIfCancelled();
        const Job& job = jobs[i];
        std::call_once(built[job.subject], [&] {
          models[job.subject] = std::make_shared<SubjectModel>(identityOf(o, job.subject));
        });
        writeScan(dir, o, makeScan(o, *models[job.subject], job.id));
        const int n = ++done;
        progress.report(static_cast<double>(n) / jobs.size(), job.id.stem());
      },
      o.threads);

  nlohmann::json db = {{"format", "persona-synth-database"},
                       {"version", 1},
                       {"generator", std::string("persona ") + PERSONA_VERSION_STRING},
                       {"seed", o.seed},
                       {"subjects", o.subjects},
                       {"scans", jobs.size()},
                       {"options",
                        {{"crop", toString(o.crop)},
                         {"head_rotation", o.headRotation},
                         {"depth_noise", o.depthNoise},
                         {"pts_noise", o.ptsNoise},
                         {"hand_noise_2d", o.handNoise2D},
                         {"hand_noise_3d", o.handNoise3D},
                         {"cell_size", o.cellSize},
                         {"image_width", o.imageWidth},
                         {"image_height", o.imageHeight},
                         {"dropout", o.dropoutRate},
                         {"missing_landmarks", o.missingLandmarkRate},
                         {"excluded_scans", o.excludedScans}}}};
  writeFileAtomic(dir / "database.json", db.dump(1) + "\n");
  SynthSummary summary;
  summary.subjects = o.subjects;
  summary.scans = static_cast<int>(jobs.size());
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace persona
