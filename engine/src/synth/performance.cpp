#include "persona/synth/performance.h"

#include <Eigen/LU>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>

#include "actions.h"
#include "core/json_fields.h"
#include "persona/core/classes.h"
#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/core/parallel.h"
#include "persona/core/random.h"
#include "persona/mask/mask_topology.h"
#include "persona/prep/preprocessor.h"
#include "persona/track/video_writer.h"
#include "render.h"
#include "subject.h"

namespace persona {

using nlohmann::json;
using synth::Activation;
using synth::SubjectModel;

namespace {
// Keys of the performance's random streams (beside the generator's per-subject and per-scan
// streams, which they never share).
constexpr std::uint64_t kPerformanceStream = 0x50657266ULL;  // "Perf"
enum Stream : std::uint64_t {
  kEventStream = 1,
  kCameraStream = 2,
  kHeadStream = 3,
  kNoiseStream = 4
};

double easeInOut(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * (3.0 - 2.0 * u);
}
double round4(double v) { return std::round(v * 1e4) / 1e4; }

// "AU12" (both sides), "AU12L", "AU12R" → the rig's AU and the sides; nullopt when not one.
std::optional<std::pair<synth::AU, synth::Sides>> parseActionUnit(const std::string& name) {
  if (name.size() < 3 || name.compare(0, 2, "AU") != 0) return std::nullopt;
  std::string digits = name.substr(2);
  synth::Sides sides = synth::Sides::Both;
  if (!digits.empty() && (digits.back() == 'L' || digits.back() == 'R')) {
    sides = digits.back() == 'L' ? synth::Sides::Left : synth::Sides::Right;
    digits.pop_back();
  }
  if (digits.empty() || digits.size() > 2 ||
      !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return std::nullopt;
  const auto au = synth::auFromFacs(std::stoi(digits));
  if (!au) return std::nullopt;
  return std::pair{*au, sides};
}

std::string rigActionUnits() {
  std::string s;
  for (int a = 0; a < synth::kAUCount; ++a)
    s += (a ? ", " : "") + std::string("AU") +
         std::to_string(synth::facsNumber(static_cast<synth::AU>(a)));
  return s;
}

// The AUs an event asks for, before the subject's own strength and style.
synth::Recipe recipeOf(const PerformanceEvent& e) {
  synth::Recipe recipe;
  if (!e.className.empty())
    for (const synth::Step& step : *synth::recipeOf(e.className))
      recipe.push_back({step.au, step.intensity * e.intensity, step.sides});
  for (const auto& [name, value] : e.actionUnits) {
    const auto au = parseActionUnit(name);
    recipe.push_back({au->first, value * e.intensity, au->second});
  }
  return recipe;
}

json points2(const Points2& ps) {
  json a = json::array();
  for (const auto& p : ps) a.push_back({round4(p.x()), round4(p.y())});
  return a;
}
json points3(const Points3& ps) {
  json a = json::array();
  for (const auto& p : ps) a.push_back({round4(p.x()), round4(p.y()), round4(p.z())});
  return a;
}
json rounded(const std::map<std::string, double>& m) {
  json o = json::object();
  for (const auto& [k, v] : m) o[k] = round4(v);
  return o;
}
}  // namespace

// ------------------------------------------------------------------ events and scripts

double PerformanceEvent::weight(double t) const {
  if (t <= onset || t >= end) return 0.0;
  if (t < apex) return easeInOut((t - onset) / (apex - onset));
  if (t <= offset) return 1.0;
  return easeInOut((end - t) / (end - offset));
}

const char* PerformanceEvent::phase(double t) const {
  if (weight(t) <= 0.0) return "";
  if (t < apex) return "onset";
  return t <= offset ? "apex" : "offset";
}

std::string PerformanceEvent::displayLabel() const {
  if (!label.empty()) return label;
  std::string s = className;
  for (const auto& [name, value] : actionUnits) s += (s.empty() ? "" : "+") + name;
  return s;
}

double PerformanceScript::length() const {
  if (duration > 0) return duration;
  double last = kNeutralLead;
  for (const auto& e : events) last = std::max(last, e.end);
  return last + 1.0;
}

int PerformanceScript::frameCount() const {
  return std::max(1, static_cast<int>(std::lround(length() * fps)));
}

void PerformanceScript::check(const std::string& file) const {
  auto fail = [&](const std::string& field, const std::string& what) {
    throw FormatError(what, file, -1, field);
  };
  if (!(fps >= 1.0 && fps <= 120.0)) fail("fps", "must be 1..120 frames per second");
  if (events.empty()) fail("events", "no events: a performance needs at least one");
  double lastEnd = 0.0;
  for (std::size_t i = 0; i < events.size(); ++i) {
    const PerformanceEvent& e = events[i];
    const std::string at = "events[" + std::to_string(i) + "]";
    if (e.className.empty() && e.actionUnits.empty()) fail(at, "needs a \"class\" or \"aus\"");
    if (!e.className.empty()) {
      if (!findClass(e.className))
        fail(at + ".class", "'" + e.className + "' is not a class of the class table");
      const synth::Recipe* recipe = synth::recipeOf(e.className);
      if (!recipe || recipe->empty())
        fail(at + ".class", "'" + e.className + "' performs no action units");
    }
    for (const auto& [name, value] : e.actionUnits) {
      if (!parseActionUnit(name))
        fail(at + ".aus." + name, "not an action unit of the rig (" + rigActionUnits() +
                                      ", optionally with L or R for one side)");
      if (!(std::isfinite(value) && value > 0 && value <= 3))
        fail(at + ".aus." + name, "intensity must be in (0, 3]");
    }
    if (!(std::isfinite(e.intensity) && e.intensity > 0 && e.intensity <= 3))
      fail(at + ".intensity", "must be in (0, 3]");
    for (const auto& [name, v] : {std::pair{"onset", e.onset}, std::pair{"apex", e.apex},
                                  std::pair{"offset", e.offset}, std::pair{"end", e.end}})
      if (!std::isfinite(v)) fail(at + "." + name, "not finite");
    if (e.onset < kNeutralLead)
      fail(at + ".onset", "starts at " + std::to_string(e.onset) +
                              " s, inside the first second (which stays neutral)");
    if (!(e.apex > e.onset)) fail(at + ".apex", "must be after the onset");
    if (!(e.offset >= e.apex)) fail(at + ".offset", "must not be before the apex");
    if (!(e.end > e.offset)) fail(at + ".end", "must be after the offset");
    lastEnd = std::max(lastEnd, e.end);
  }
  if (!std::isfinite(duration) || duration < 0) fail("duration", "must be >= 0");
  if (duration > 0 && duration < lastEnd)
    fail("duration", "ends at " + std::to_string(duration) + " s, before the last event (" +
                         std::to_string(lastEnd) + " s)");
  if (length() * fps > 1e6) fail("duration", "more than a million frames");
}

PerformanceScript defaultPerformanceScript() {
  PerformanceScript s;
  s.fps = 25.0;
  // Tenths of a second, so that the times print as written.
  int t = static_cast<int>(PerformanceScript::kNeutralLead * 10);
  for (const ExpressionClass& c : expressionClasses()) {
    if (c.category == Category::Neutral) continue;
    PerformanceEvent e;
    e.className = c.name;
    e.onset = t / 10.0;
    e.apex = (t + 3) / 10.0;
    e.offset = (t + 11) / 10.0;
    e.end = (t + 14) / 10.0;
    s.events.push_back(e);
    t += 17;
  }
  s.check("default script");
  return s;
}

PerformanceScript parsePerformanceScript(const std::string& text, const std::string& file) {
  const json j = detail::parseJson(text, file);
  const detail::JsonFields rd{file};
  if (!j.is_object()) rd.fail("", "not a JSON object");
  for (const auto& [key, value] : j.items())
    if (key != "format" && key != "version" && key != "fps" && key != "duration" && key != "events")
      rd.fail(key, "unknown field (expected format, version, fps, duration, events)");
  if (j.contains("format") && rd.string(j["format"], "format") != "persona-performance-script")
    rd.fail("format", "expected \"persona-performance-script\"");
  if (j.contains("version")) rd.version(j["version"], PerformanceScript::kFormatVersion, "script");
  PerformanceScript s;
  if (j.contains("fps")) s.fps = rd.number(j["fps"], "fps");
  if (j.contains("duration")) s.duration = rd.number(j["duration"], "duration");
  const json& events = rd.at(j, "events", "");
  if (!events.is_array()) rd.fail("events", "not a list");
  for (std::size_t i = 0; i < events.size(); ++i) {
    const json& ej = events[i];
    const std::string at = "events[" + std::to_string(i) + "]";
    if (!ej.is_object()) rd.fail(at, "not an object");
    PerformanceEvent e;
    for (const auto& [key, value] : ej.items()) {
      const std::string field = at + "." + key;
      if (key == "class")
        e.className = rd.string(value, field);
      else if (key == "label")
        e.label = rd.string(value, field);
      else if (key == "intensity")
        e.intensity = rd.number(value, field);
      else if (key == "onset")
        e.onset = rd.number(value, field);
      else if (key == "apex")
        e.apex = rd.number(value, field);
      else if (key == "offset")
        e.offset = rd.number(value, field);
      else if (key == "end")
        e.end = rd.number(value, field);
      else if (key == "aus") {
        if (!value.is_object()) rd.fail(field, "not an object of \"AU12\": intensity");
        for (const auto& [name, v] : value.items())
          e.actionUnits[name] = rd.number(v, field + "." + name);
      } else {
        rd.fail(field,
                "unknown field (expected class, aus, label, intensity, onset, apex, offset, end)");
      }
    }
    for (const char* key : {"onset", "apex", "offset", "end"}) rd.at(ej, key, at + ".");
    s.events.push_back(std::move(e));
  }
  s.check(file);
  return s;
}

PerformanceScript readPerformanceScript(const std::filesystem::path& path) {
  return parsePerformanceScript(readTextFile(path), path.string());
}

std::string serializePerformanceScript(const PerformanceScript& s) {
  json events = json::array();
  for (const auto& e : s.events) {
    json ej = json::object();
    if (!e.className.empty()) ej["class"] = e.className;
    if (!e.actionUnits.empty()) ej["aus"] = e.actionUnits;
    if (!e.label.empty()) ej["label"] = e.label;
    ej["intensity"] = e.intensity;
    ej["onset"] = e.onset;
    ej["apex"] = e.apex;
    ej["offset"] = e.offset;
    ej["end"] = e.end;
    events.push_back(ej);
  }
  const json j = {{"format", "persona-performance-script"},
                  {"version", PerformanceScript::kFormatVersion},
                  {"fps", s.fps},
                  {"duration", s.length()},
                  {"events", events}};
  return j.dump(1) + "\n";
}

void PerformanceOptions::check() const {
  PERSONA_CHECK_OPTION(subject, subject >= 0 && subject <= 999, "must be 0..999");
  PERSONA_CHECK_OPTION(take, take >= 0, "must be >= 0");
  PERSONA_CHECK_OPTION(ptsNoise, ptsNoise >= 0 && std::isfinite(ptsNoise), "must be >= 0");
  PERSONA_CHECK_OPTION(headMotion, headMotion >= 0 && headMotion <= 20, "must be 0..20 degrees");
  PERSONA_CHECK_OPTION(imageWidth, imageWidth >= 200 && imageWidth <= 4000, "must be 200..4000");
  PERSONA_CHECK_OPTION(imageHeight, imageHeight >= 200 && imageHeight <= 4000, "must be 200..4000");
}

// ------------------------------------------------------------------ the performer

struct SyntheticPerformer::Impl {
  PerformanceScript script;
  PerformanceOptions options;
  SubjectModel model;
  std::uint64_t stream = 0;
  std::vector<Activation> events;  // each event at full weight
  SubjectModel::Camera camera;
  // Head motion: per axis (yaw, pitch, roll) two sines, frequency (Hz) and phase.
  std::array<std::array<double, 4>, 3> head{};
  const MaskTopology& topology = MaskTopology::standard();
  Points2 seeds;  // canonical positions of the mask's vertices at rest (start of the depth search)

  Impl(PerformanceScript s, PerformanceOptions o)
      : script(std::move(s)), options(o), model(synth::subjectIdentity(o.seed, o.subject)) {
    stream = deriveSeed(o.seed, {static_cast<std::uint64_t>(o.subject), kPerformanceStream,
                                 static_cast<std::uint64_t>(o.take)});
    for (std::size_t e = 0; e < script.events.size(); ++e) {
      Rng rng(deriveSeed(stream, {kEventStream, e}));
      events.push_back(synth::sampleActivation(recipeOf(script.events[e]), model.rig().identity(),
                                               rng, options.leakage));
    }
    Rng cameraRng(deriveSeed(stream, {kCameraStream}));
    camera = synth::sampleCamera(o.imageWidth, o.imageHeight, cameraRng);
    Rng headRng(deriveSeed(stream, {kHeadStream}));
    for (auto& axis : head) {
      axis[0] = uniform(headRng, 0.08, 0.2);
      axis[1] = uniform(headRng, 0.0, 2.0 * M_PI);
      axis[2] = uniform(headRng, 0.25, 0.45);
      axis[3] = uniform(headRng, 0.0, 2.0 * M_PI);
    }
    seeds = topology.derive2D(model.rig().ibug());
  }

  Activation activationAt(double t, std::vector<PerformanceActive>* active) const {
    Activation act{};
    for (std::size_t e = 0; e < events.size(); ++e) {
      const PerformanceEvent& ev = script.events[e];
      const double w = ev.weight(t);
      if (w <= 0.0) continue;
      for (int a = 0; a < synth::kAUCount; ++a)
        for (int side = 0; side < 2; ++side) act[a][side] += w * events[e][a][side];
      if (active)
        active->push_back({static_cast<int>(e), ev.displayLabel(), ev.className, w, ev.phase(t)});
    }
    return act;
  }

  Eigen::Vector3d headAt(double t) const {
    if (options.headMotion <= 0) return Eigen::Vector3d::Zero();
    const double amplitude[3] = {options.headMotion, 0.6 * options.headMotion,
                                 0.4 * options.headMotion};
    Eigen::Vector3d deg;
    for (int k = 0; k < 3; ++k) {
      const auto& h = head[k];
      deg[k] = amplitude[k] * (0.7 * std::sin(2 * M_PI * h[0] * t + h[1]) +
                               0.3 * std::sin(2 * M_PI * h[2] * t + h[3]));
    }
    return deg;
  }

  // Depth of the deformed face (head frame) under `target`: z of the canonical point whose
  // deformed x, y is `target`. Newton's method from the nearest deformed seed; where the
  // displacement folds or collapses the skin (a closing lid) and Newton stalls, a search on a
  // canonical grid around the seed refined by compass search, taking the front-most of the
  // points found (what a z-buffer shows).
  std::optional<double> surfaceDepth(const Activation& act, const Points2& deformedSeeds,
                                     const Point2& target) const {
    const synth::FaceRig& rig = model.rig();
    std::size_t best = 0;
    for (std::size_t k = 1; k < seeds.size(); ++k)
      if ((deformedSeeds[k] - target).squaredNorm() < (deformedSeeds[best] - target).squaredNorm())
        best = k;
    auto miss = [&](const Point2& q) {
      const Eigen::Vector3d d = rig.displacement(act, q.x(), q.y());
      return Point2(target.x() - q.x() - d.x(), target.y() - q.y() - d.y());
    };
    auto depthAt = [&](const Point2& q) -> std::optional<double> {
      if (!rig.onHead(q.x(), q.y())) return std::nullopt;
      return rig.neutralZ(q.x(), q.y()) + rig.displacement(act, q.x(), q.y()).z();
    };
    const Point2 start = seeds[best] + (target - deformedSeeds[best]);
    Point2 c = start, r = miss(c);
    constexpr double h = 1e-4;
    for (int it = 0; it < 40 && r.norm() > 1e-9; ++it) {
      Eigen::Matrix2d J;  // of the deformation, = −d(miss)/dc
      J.col(0) = (r - miss(c + Point2(h, 0))) / h;
      J.col(1) = (r - miss(c + Point2(0, h))) / h;
      if (!(std::abs(J.determinant()) > 1e-6)) break;
      const Point2 step = J.inverse() * r;
      double lambda = 1.0;
      Point2 next = c + step, rn = miss(next);
      while (rn.norm() >= r.norm() && lambda > 1.0 / 64) {
        lambda *= 0.5;
        next = c + lambda * step;
        rn = miss(next);
      }
      if (rn.norm() >= r.norm()) break;
      c = next;
      r = rn;
    }
    if (r.norm() < 1e-6) return depthAt(c);

    // Fallback: every local minimum of the miss on a 1 mm grid, refined, front-most kept.
    constexpr int kHalf = 16;
    std::vector<std::pair<double, Point2>> cells;
    for (int j = -kHalf; j <= kHalf; ++j)
      for (int i = -kHalf; i <= kHalf; ++i) {
        const Point2 q = start + Point2(i, j);
        const double m = miss(q).norm();
        if (m < 2.0) cells.emplace_back(m, q);
      }
    std::sort(cells.begin(), cells.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    std::optional<double> front, closest;
    double closestMiss = 1e9;
    std::vector<Point2> tried;
    for (const auto& [m, q0] : cells) {
      if (tried.size() >= 6) break;
      const Point2 start = q0;  // clang 14 cannot capture a structured binding
      if (std::any_of(tried.begin(), tried.end(),
                      [&](const Point2& t) { return (t - start).norm() < 2.5; }))
        continue;
      tried.push_back(q0);
      Point2 q = q0;
      double mq = m;
      for (double step = 0.5; step > 1e-7;) {
        bool moved = false;
        for (const Point2& dir : {Point2(1, 0), Point2(-1, 0), Point2(0, 1), Point2(0, -1)}) {
          const double mn = miss(q + step * dir).norm();
          if (mn < mq) {
            q += step * dir;
            mq = mn;
            moved = true;
            break;
          }
        }
        if (!moved) step *= 0.5;
      }
      const auto z = depthAt(q);
      if (!z) continue;
      if (mq < 1e-4 && (!front || *z > *front)) front = z;
      if (mq < closestMiss) {
        closestMiss = mq;
        closest = z;
      }
    }
    // The lid fields jump by up to 0.05 mm at the eye corners: a target in such a seam has
    // no exact preimage; the nearest point found stands for it.
    if (front) return front;
    return closestMiss < 0.1 ? closest : std::nullopt;
  }

  PerformanceFrame makeFrame(int index, const Activation& act, const Eigen::Vector3d& headDeg,
                             bool noise) const {
    PerformanceFrame f;
    f.index = index;
    f.time = index / script.fps;
    f.actions = synth::describe(act);
    f.head = headDeg;
    const SubjectModel::Pose rest;
    const SubjectModel::Pose pose = synth::headPose(headDeg.x(), headDeg.y(), headDeg.z());
    const synth::FaceRig& rig = model.rig();
    Points2 xy;
    for (const auto& p : rig.ibug()) {
      const Eigen::Vector3d q = model.pose(act, rest, p.x(), p.y());
      f.landmarks.push_back(q);
      xy.push_back(q.head<2>());
      f.truthImage.push_back(camera.project(pose.apply(q)));
    }
    if (noise && options.ptsNoise > 0) {
      Rng rng(deriveSeed(stream, {kNoiseStream, static_cast<std::uint64_t>(index)}));
      for (const auto& p : f.truthImage) {
        const double nx = normal(rng, 0, options.ptsNoise);
        const double ny = normal(rng, 0, options.ptsNoise);
        f.points.emplace_back(p.x() + nx, p.y() + ny);
      }
    } else {
      f.points = f.truthImage;
    }
    // The control mask as preprocessing builds it from a scan, on the noise-free face.
    Points2 deformedSeeds;
    for (const auto& s : seeds) {
      const Eigen::Vector3d d = rig.displacement(act, s.x(), s.y());
      deformedSeeds.emplace_back(s.x() + d.x(), s.y() + d.y());
    }
    std::vector<int> missing;
    const Points3 mask = topology.build3D(
        topology.derive2D(xy), [&](const Point2& p) { return surfaceDepth(act, deformedSeeds, p); },
        &missing);
    if (!missing.empty())
      throw Error("frame " + std::to_string(index) + ": no face under control mask vertex " +
                  std::to_string(missing.front()));
    const MaskRegistration reg = registerMaskToStandard(mask, topology);
    f.mask = reg.registered;
    f.maskRms = reg.rms;
    return f;
  }
};

SyntheticPerformer::SyntheticPerformer(PerformanceScript script, PerformanceOptions options) {
  options.check();
  script.check("script");
  impl_ = std::make_unique<Impl>(std::move(script), options);
}
SyntheticPerformer::~SyntheticPerformer() = default;

const PerformanceScript& SyntheticPerformer::script() const { return impl_->script; }
const PerformanceOptions& SyntheticPerformer::options() const { return impl_->options; }
int SyntheticPerformer::frameCount() const { return impl_->script.frameCount(); }

std::map<std::string, double> SyntheticPerformer::eventActions(int event) const {
  return synth::describe(impl_->events.at(static_cast<std::size_t>(event)));
}

PerformanceFrame SyntheticPerformer::frame(int index) const {
  if (index < 0 || index >= frameCount())
    throw InvalidArgument("frame " + std::to_string(index) + " is outside the performance (0.." +
                          std::to_string(frameCount() - 1) + ")");
  const double t = index / impl_->script.fps;
  std::vector<PerformanceActive> active;
  const Activation act = impl_->activationAt(t, &active);
  PerformanceFrame f = impl_->makeFrame(index, act, impl_->headAt(t), true);
  f.active = std::move(active);
  const PerformanceActive* strongest = nullptr;
  for (const auto& a : f.active)
    if (!strongest || a.weight > strongest->weight) strongest = &a;
  f.className = strongest && strongest->weight >= 0.5 ? strongest->className : "N";
  return f;
}

PerformanceFrame SyntheticPerformer::neutral() const {
  PerformanceFrame f = impl_->makeFrame(0, Activation{}, Eigen::Vector3d::Zero(), false);
  f.className = "N";
  return f;
}

RgbImage SyntheticPerformer::image(int index) const {
  if (index < 0 || index >= frameCount())
    throw InvalidArgument("frame " + std::to_string(index) + " is outside the performance");
  const double t = index / impl_->script.fps;
  const Eigen::Vector3d deg = impl_->headAt(t);
  RgbImage image;
  impl_->model.renderPhoto(impl_->activationAt(t, nullptr),
                           synth::headPose(deg.x(), deg.y(), deg.z()), impl_->camera,
                           impl_->options.imageWidth, impl_->options.imageHeight, image);
  return image;
}

// ------------------------------------------------------------------ outputs

std::vector<PerformanceFrame> performFrames(const SyntheticPerformer& performer, unsigned threads,
                                            const Progress& progress) {
  const int n = performer.frameCount();
  std::vector<PerformanceFrame> frames(static_cast<std::size_t>(n));
  std::atomic<int> done{0};
  parallelFor(
      frames.size(),
      [&](std::size_t i) {
        progress.throwIfCancelled();
        frames[i] = performer.frame(static_cast<int>(i));
        const int k = ++done;
        if (k % 16 == 0 || k == n)
          progress.report(static_cast<double>(k) / n, "frame " + std::to_string(i));
      },
      threads);
  return frames;
}

Track performanceTrack(const SyntheticPerformer& performer,
                       const std::vector<PerformanceFrame>& frames, const std::string& videoPath) {
  const PerformanceOptions& o = performer.options();
  Track track;
  track.tracker = "synth";
  track.video.path = videoPath;
  track.video.fps = performer.script().fps;
  track.video.width = o.imageWidth;
  track.video.height = o.imageHeight;
  track.video.frameCount = performer.frameCount();
  FaceTrack face;
  face.id = 0;
  ScanId id;
  id.subject = o.subject;
  face.label = id.subjectName();
  for (const auto& f : frames) {
    TrackFrame tf;
    tf.index = f.index;
    tf.time = f.time;
    tf.success = true;
    tf.confidence = 1.0;
    tf.points = f.points;
    tf.source = FrameSource::Imported;
    face.frames.push_back(std::move(tf));
  }
  track.faces.push_back(std::move(face));
  validateTrack(track, "synthetic performance");
  return track;
}

std::string serializePerformanceTruth(const SyntheticPerformer& performer,
                                      const std::vector<PerformanceFrame>& frames) {
  const PerformanceScript& s = performer.script();
  const PerformanceOptions& o = performer.options();
  json events = json::array();
  for (std::size_t e = 0; e < s.events.size(); ++e) {
    const PerformanceEvent& ev = s.events[e];
    events.push_back({{"index", e},
                      {"label", ev.displayLabel()},
                      {"class", ev.className},
                      {"onset", ev.onset},
                      {"apex", ev.apex},
                      {"offset", ev.offset},
                      {"end", ev.end},
                      {"actions", rounded(performer.eventActions(static_cast<int>(e)))}});
  }
  json fs = json::array();
  for (const PerformanceFrame& f : frames) {
    json active = json::array();
    for (const auto& a : f.active)
      active.push_back({{"event", a.event},
                        {"label", a.label},
                        {"class", a.className},
                        {"weight", round4(a.weight)},
                        {"phase", a.phase}});
    fs.push_back({{"index", f.index},
                  {"time", round4(f.time)},
                  {"class", f.className},
                  {"active", active},
                  {"actions", rounded(f.actions)},
                  {"head", {round4(f.head.x()), round4(f.head.y()), round4(f.head.z())}},
                  {"landmarks_image", points2(f.truthImage)},
                  {"mask", points3(f.mask)},
                  {"mask_rms", round4(f.maskRms)}});
  }
  ScanId id;
  id.subject = o.subject;
  const PerformanceFrame rest = performer.neutral();
  const json j = {
      {"format", "persona-performance-truth"},
      {"version", 1},
      {"subject", o.subject},
      {"subject_name", id.subjectName()},
      {"seed", o.seed},
      {"take", o.take},
      {"fps", s.fps},
      {"frame_count", performer.frameCount()},
      {"image", {{"width", o.imageWidth}, {"height", o.imageHeight}}},
      {"pts_noise", o.ptsNoise},
      {"head_motion", o.headMotion},
      {"leakage", o.leakage},
      {"mask_vertices", MaskTopology::standard().vertexCount()},
      {"neutral", {{"landmarks_image", points2(rest.truthImage)}, {"mask", points3(rest.mask)}}},
      {"events", events},
      {"frames", fs}};
  return j.dump() + "\n";
}

void writePerformanceTruth(const std::filesystem::path& path, const SyntheticPerformer& performer,
                           const std::vector<PerformanceFrame>& frames) {
  if (path.has_parent_path()) ensureDirectory(path.parent_path());
  writeFileAtomic(path, serializePerformanceTruth(performer, frames));
}

PerformanceTruth parsePerformanceTruth(const std::string& text, const std::string& file) {
  const json j = detail::parseJson(text, file, "not a performance truth file (corrupt JSON)");
  return detail::guardJson(file, [&] {
    const detail::JsonFields rd{file};
    rd.formatVersion(j, "persona-performance-truth", 1, "performance truth");
    PerformanceTruth t;
    t.file = file;
    t.subject = rd.integer(rd.at(j, "subject", ""), "subject", 0);
    t.take = rd.integer(rd.at(j, "take", ""), "take", 0);
    const json& seed = rd.at(j, "seed", "");
    if (!seed.is_number_unsigned()) rd.fail("seed", "expected a whole number >= 0");
    t.seed = seed.get<std::uint64_t>();
    t.fps = rd.number(rd.at(j, "fps", ""), "fps");
    if (t.fps <= 0) rd.fail("fps", "must be positive");
    const int count = rd.integer(rd.at(j, "frame_count", ""), "frame_count", 0);
    const std::size_t vertices = static_cast<std::size_t>(MaskTopology::standard().vertexCount());
    const json& events = rd.at(j, "events", "");
    if (!events.is_array()) rd.fail("events", "not a list");
    for (std::size_t i = 0; i < events.size(); ++i) {
      const std::string f = "events[" + std::to_string(i) + "].";
      const json& e = events[i];
      PerformanceTruth::Event ev;
      ev.label = rd.string(rd.at(e, "label", f), f + "label");
      ev.className = rd.string(rd.at(e, "class", f), f + "class");
      ev.onset = rd.number(rd.at(e, "onset", f), f + "onset");
      ev.apex = rd.number(rd.at(e, "apex", f), f + "apex");
      ev.offset = rd.number(rd.at(e, "offset", f), f + "offset");
      ev.end = rd.number(rd.at(e, "end", f), f + "end");
      t.events.push_back(std::move(ev));
    }
    const json& frames = rd.at(j, "frames", "");
    if (!frames.is_array()) rd.fail("frames", "not a list");
    if (frames.size() != static_cast<std::size_t>(count))
      rd.fail("frames", "holds " + std::to_string(frames.size()) + " frames, frame_count says " +
                            std::to_string(count) + " (truncated?)");
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const std::string f = "frames[" + std::to_string(i) + "].";
      const json& fj = frames[i];
      PerformanceTruth::Frame fr;
      fr.index = rd.integer(rd.at(fj, "index", f), f + "index");
      if (fr.index != static_cast<int>(i))
        rd.fail(f + "index", "expected " + std::to_string(i) + ", found " +
                                 std::to_string(fr.index) + " (frames out of order)");
      fr.time = rd.number(rd.at(fj, "time", f), f + "time");
      fr.className = rd.string(rd.at(fj, "class", f), f + "class");
      fr.mask = rd.pointList<3, Points3>(rd.at(fj, "mask", f), f + "mask", vertices, "vertices");
      fr.image = rd.pointList<2, Points2>(rd.at(fj, "landmarks_image", f), f + "landmarks_image",
                                          static_cast<std::size_t>(ibug::kCount));
      t.frames.push_back(std::move(fr));
    }
    return t;
  });
}

PerformanceTruth readPerformanceTruth(const std::filesystem::path& path) {
  return parsePerformanceTruth(readTextFile(path), path.string());
}

void checkSameScript(const PerformanceTruth& a, const PerformanceTruth& b) {
  auto fail = [&](const std::string& what) {
    throw FormatError("not the same script as " + a.file + ": " + what, b.file);
  };
  if (a.fps != b.fps) fail("fps " + std::to_string(b.fps) + " vs " + std::to_string(a.fps));
  if (a.frames.size() != b.frames.size())
    fail(std::to_string(b.frames.size()) + " frames vs " + std::to_string(a.frames.size()));
  if (a.events.size() != b.events.size())
    fail(std::to_string(b.events.size()) + " events vs " + std::to_string(a.events.size()));
  for (std::size_t i = 0; i < a.events.size(); ++i) {
    const auto& x = a.events[i];
    const auto& y = b.events[i];
    if (x.label != y.label || x.className != y.className || x.onset != y.onset ||
        x.apex != y.apex || x.offset != y.offset || x.end != y.end)
      fail("events[" + std::to_string(i) + "] differs ('" + y.label + "' vs '" + x.label + "')");
  }
}

PerformanceVideo writePerformanceVideo(const std::filesystem::path& path,
                                       const SyntheticPerformer& performer, unsigned threads,
                                       const Progress& progress) {
  const PerformanceOptions& o = performer.options();
  VideoFileWriter writer(path, performer.script().fps, o.imageWidth, o.imageHeight);
  const int n = performer.frameCount();
  const int batch = static_cast<int>(4 * (threads ? threads : defaultThreadCount()));
  std::vector<RgbImage> images(static_cast<std::size_t>(batch));
  PerformanceVideo result;
  for (int first = 0; first < n; first += batch) {
    if (progress.cancelled()) {
      result.cancelled = true;
      break;
    }
    const int count = std::min(batch, n - first);
    parallelFor(
        static_cast<std::size_t>(count),
        [&](std::size_t k) { images[k] = performer.image(first + static_cast<int>(k)); }, threads);
    for (int k = 0; k < count; ++k) writer.write(images[static_cast<std::size_t>(k)]);
    progress.report(static_cast<double>(first + count) / n,
                    "frame " + std::to_string(first + count - 1));
  }
  writer.finish();
  result.frames = writer.frames();
  return result;
}

}  // namespace persona
