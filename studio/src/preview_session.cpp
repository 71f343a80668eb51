#include "preview_session.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "persona/avatar/avatar.h"
#include "persona/avatar/render.h"
#include "persona/core/error.h"
#include "persona/mask/mask_topology.h"
#include "persona/persona/pipeline.h"
#include "review_session.h"
#include "task_runner.h"

namespace studio {

namespace fs = std::filesystem;

namespace {
fs::path toPath(const QString& s) { return fs::path(s.toStdString()); }
QString fromPath(const fs::path& p) { return QString::fromStdString(p.string()); }

// A path recorded in a file: as it is when it exists, else relative to that file's folder.
fs::path resolve(const std::string& recorded, const fs::path& recordedIn) {
  if (recorded.empty()) return {};
  std::error_code ec;
  const fs::path p(recorded);
  if (fs::exists(p, ec)) return fs::absolute(p, ec);
  if (p.is_relative() && fs::exists(recordedIn.parent_path() / p, ec))
    return recordedIn.parent_path() / p;
  return {};
}

// The workspace source with this file name, if any.
fs::path byFileName(const std::string& recorded, const std::vector<fs::path>& sources) {
  const fs::path name = fs::path(recorded).filename();
  for (const auto& s : sources)
    if (!name.empty() && s.filename() == name) return s;
  return {};
}
}  // namespace

PreviewInputs readPreviewInputs(const fs::path& keyframes, const std::vector<fs::path>& personas,
                                const std::vector<fs::path>& videos,
                                const std::vector<fs::path>& models, const fs::path& avatarMesh,
                                int blend) {
  PreviewInputs in;
  in.keyframesFile = fromPath(keyframes);
  in.keyframes = persona::readKeyframes(keyframes);
  const persona::DriveResult& kf = in.keyframes;
  // The Persona: the path the keyframes record, else a workspace source of that identity.
  fs::path personaPath = resolve(kf.personaPath, keyframes);
  if (!personaPath.empty()) {
    in.persona = persona::readPersona(personaPath);
    if (persona::personaIdentity(in.persona) != kf.personaIdentity) personaPath.clear();
  }
  if (personaPath.empty())
    for (const auto& p : personas) {
      std::error_code ec;
      if (!fs::exists(p, ec)) continue;
      persona::Persona candidate = persona::readPersona(p);
      if (persona::personaIdentity(candidate) == kf.personaIdentity) {
        personaPath = p;
        in.persona = std::move(candidate);
        in.notes.push_back("Persona " + p.string() + " (the workspace's, same identity)");
        break;
      }
    }
  if (personaPath.empty())
    throw persona::IoError(keyframes.string() + ": persona.path: no Persona of identity " +
                           kf.personaIdentity + " at '" + kf.personaPath +
                           "' or among the workspace's Personas: add it to the workspace");
  in.personaFile = fromPath(personaPath);
  persona::checkSamePersona(kf, in.persona, keyframes.string(), personaPath.string());
  // The user's track, as the keyframes name it.
  const fs::path trackPath = resolve(kf.trackPath, keyframes);
  if (trackPath.empty())
    throw persona::IoError(keyframes.string() + ": user.track: no such track '" + kf.trackPath +
                           "'");
  in.trackFile = fromPath(trackPath);
  in.track = persona::readKeyframesTrack(trackPath, kf);  // corrected as it was driven
  persona::checkKeyframesTrack(kf, in.track, keyframes.string());
  // The videos: the track's (the Persona's for the actor), else a workspace video source.
  auto video = [&](const std::string& recorded, const fs::path& in_, const char* what) {
    fs::path v = resolve(recorded, in_);
    if (v.empty()) v = byFileName(recorded, videos);
    if (v.empty())
      throw persona::IoError(in_.string() + ": " + what + ": no such video '" + recorded +
                             "': add it to the workspace");
    return v;
  };
  in.userVideo = fromPath(
      video(in.track.video.path.empty() ? kf.video : in.track.video.path, trackPath, "video.path"));
  in.actorVideo = fromPath(video(in.persona.trackVideo, personaPath, "actor.video"));
  // The model (for driving again): the Persona's, else a workspace model of its identity.
  const fs::path modelPath = resolve(in.persona.modelPath, personaPath);
  if (!modelPath.empty()) in.modelFile = fromPath(modelPath);
  for (const auto& m : models)
    if (in.modelFile.isEmpty() && fs::exists(m)) in.modelFile = fromPath(m);
  in.avatar = persona::avatar::loadBoundAvatar(avatarMesh);
  in.deformer = std::make_shared<persona::avatar::Deformer>(in.avatar.avatar, in.avatar.binding);
  in.plan = persona::avatar::planPreview(kf, in.persona, blend, true);
  return in;
}

PreviewSession::PreviewSession(ReviewSession* review, QObject* parent)
    : QObject(parent), review_(review) {
  timer_.setTimerType(Qt::PreciseTimer);
  connect(&timer_, &QTimer::timeout, this, &PreviewSession::tick);
}

PreviewSession::~PreviewSession() = default;

QStringList PreviewSession::keyframesFiles() const {
  QStringList out;
  if (!review_->hasWorkspace()) return out;
  for (const auto& p : review_->workspace()->sources(persona::SourceKind::Keyframes))
    out << fromPath(p);
  return out;
}

void PreviewSession::error(const QString& what, const std::exception& e) {
  emit review_->message(ReviewSession::Error, what + ": " + QString::fromUtf8(e.what()));
}

namespace {
struct Sources {
  std::vector<fs::path> personas, videos, models;
};
Sources sourcesOf(ReviewSession* review) {
  Sources s;
  if (!review->hasWorkspace()) return s;
  const persona::Workspace* ws = review->workspace();
  s.personas = ws->sources(persona::SourceKind::Persona);
  s.videos = ws->sources(persona::SourceKind::Video);
  s.models = ws->sources(persona::SourceKind::Model);
  return s;
}
}  // namespace

bool PreviewSession::load(const QString& keyframesFile) {
  if (review_->tasks()->busy()) {
    // Another job (opening the scan database, an export) runs: load when it is over.
    const bool waiting = !pending_.isEmpty();
    pending_ = keyframesFile;
    if (!waiting) {
      auto* tasks = review_->tasks();
      auto retry = [this] {
        if (pending_.isEmpty() || review_->tasks()->busy()) return;
        const QString next = std::exchange(pending_, QString());
        QTimer::singleShot(0, this, [this, next] { load(next); });
      };
      pendingConnections_ = {connect(tasks, &TaskRunner::finished, this, retry),
                             connect(tasks, &TaskRunner::failed, this, retry),
                             connect(tasks, &TaskRunner::cancelled, this, retry)};
    }
    return true;
  }
  for (const auto& c : pendingConnections_) disconnect(c);
  pendingConnections_.clear();
  const Sources s = sourcesOf(review_);
  const fs::path kf = toPath(keyframesFile), mesh = toPath(avatarMesh_);
  return review_->tasks()->start(
      tr("Open preview %1").arg(QString::fromStdString(kf.filename().string())),
      [kf, s, mesh](const persona::Progress&) -> std::any {
        return std::make_shared<PreviewInputs>(
            readPreviewInputs(kf, s.personas, s.videos, s.models, mesh));
      },
      [this](std::any result) {
        auto in = std::any_cast<std::shared_ptr<PreviewInputs>>(result);
        try {
          adopt(std::make_unique<PreviewInputs>(std::move(*in)));
        } catch (const std::exception& e) {
          error(tr("cannot open the preview"), e);
        }
      });
}

bool PreviewSession::loadNow(const QString& keyframesFile) {
  const Sources s = sourcesOf(review_);
  try {
    adopt(std::make_unique<PreviewInputs>(readPreviewInputs(
        toPath(keyframesFile), s.personas, s.videos, s.models, toPath(avatarMesh_))));
  } catch (const std::exception& e) {
    error(tr("cannot open the preview of %1").arg(keyframesFile), e);
    return false;
  }
  return true;
}

void PreviewSession::adopt(std::unique_ptr<PreviewInputs> in) {
  setPlaying(false);
  // The actor frames the preview can show: every chosen source frame, and the neutral ones.
  std::set<int> actorKeep;
  for (const auto& f : in->plan.frames)
    if (f.actorFrame >= 0) actorKeep.insert(f.actorFrame);
  for (int f : in->persona.neutral.frames) actorKeep.insert(f);
  std::set<int> userKeep(in->keyframes.neutral.frames.begin(), in->keyframes.neutral.frames.end());
  auto user = std::make_unique<VideoFrames>(toPath(in->userVideo));
  auto actor = actorKeep.empty() ? nullptr
                                 : std::make_unique<VideoFrames>(toPath(in->actorVideo), actorKeep);
  auto neutral =
      userKeep.empty() ? nullptr : std::make_unique<VideoFrames>(toPath(in->userVideo), userKeep);
  for (const auto& n : in->notes)
    emit review_->message(ReviewSession::Info, QString::fromStdString(n));
  userFrames_ = std::move(user);
  actorFrames_ = std::move(actor);
  userNeutral_ = std::move(neutral);
  renderer_.reset();  // it refers to the old avatar
  in_ = std::move(in);
  verticesFor_ = -1;
  position_ = std::clamp(position_, 0, std::max(0, frameCount() - 1));
  userFrames_->request(videoFrame());
  emit loaded();
  emit positionChanged(position_);
}

int PreviewSession::frameCount() const {
  return in_ ? static_cast<int>(in_->keyframes.frames.size()) : 0;
}

int PreviewSession::videoFrame() const {
  return frameCount() ? in_->keyframes.frames[static_cast<std::size_t>(position_)].index : -1;
}

int PreviewSession::positionOfVideoFrame(int videoFrame) const {
  if (!in_) return -1;
  const auto& fr = in_->keyframes.frames;
  const auto it =
      std::lower_bound(fr.begin(), fr.end(), videoFrame,
                       [](const persona::DrivenFrame& f, int v) { return f.index < v; });
  return it != fr.end() && it->index == videoFrame ? static_cast<int>(it - fr.begin()) : -1;
}

double PreviewSession::fps() const {
  if (!in_) return 25.0;
  if (in_->keyframes.fps > 0) return in_->keyframes.fps;
  if (in_->track.video.fps > 0) return in_->track.video.fps;
  return 25.0;
}

void PreviewSession::setPosition(int position) {
  if (!in_) return;
  position = std::clamp(position, 0, frameCount() - 1);
  if (position == position_) return;
  position_ = position;
  userFrames_->request(videoFrame());
  emit positionChanged(position_);
}

void PreviewSession::step(int delta) {
  setPlaying(false);
  setPosition(position_ + delta);
}

int PreviewSession::keyframeAfter() const {
  for (int i = position_ + 1; i < frameCount(); ++i)
    if (in_->keyframes.frames[static_cast<std::size_t>(i)].keyframe()) return i;
  return std::max(0, frameCount() - 1);
}

int PreviewSession::keyframeBefore() const {
  for (int i = position_ - 1; i >= 0; --i)
    if (in_->keyframes.frames[static_cast<std::size_t>(i)].keyframe()) return i;
  return 0;
}

void PreviewSession::setDriver(Driver d) {
  if (d == driver_) return;
  driver_ = d;
  emit driverChanged();
}

void PreviewSession::setPlaying(bool on) {
  if (on && (!in_ || frameCount() < 2)) on = false;
  if (on == playing_) return;
  playing_ = on;
  if (on) {
    if (position_ >= frameCount() - 1) setPosition(0);  // play again from the start
    playFrom_ = position_;
    clock_.start();
    timer_.start(std::max(1, static_cast<int>(std::floor(1000.0 / fps() / 2))));
  } else {
    timer_.stop();
  }
  emit playingChanged(playing_);
}

void PreviewSession::tick() {
  // The frame due by the clock, so playback holds the video's rate (late frames are skipped).
  const int due = playFrom_ + static_cast<int>(std::floor(clock_.nsecsElapsed() * 1e-9 * fps()));
  if (due >= frameCount() - 1) {
    setPosition(frameCount() - 1);
    setPlaying(false);
    return;
  }
  setPosition(due);
}

QStringList PreviewSession::componentTexts() const {
  QStringList out;
  if (!in_) return out;
  for (std::size_t k = 0; k < in_->keyframes.components.size(); ++k)
    out << QString::fromStdString(
        persona::avatar::userComponentLine(in_->keyframes, static_cast<std::size_t>(position_), k));
  return out;
}

const persona::avatar::PreviewFrame* PreviewSession::planFrame() const {
  return in_ ? &in_->plan.frames[static_cast<std::size_t>(position_)] : nullptr;
}

const persona::DrivenFrame* PreviewSession::drivenFrame() const {
  return in_ ? &in_->keyframes.frames[static_cast<std::size_t>(position_)] : nullptr;
}

const persona::Points3& PreviewSession::avatarMask() const {
  const auto* f = planFrame();
  if (!f) return persona::MaskTopology::standard().neutral();
  return driver_ == Driver::UserMask && !f->userFace.empty() ? f->userFace : f->face;
}

const persona::avatar::Vertices& PreviewSession::avatarVertices() {
  if (!in_) return vertices_;
  if (verticesFor_ != position_ || verticesDriver_ != driver_) {
    in_->deformer->deformInto(avatarMask(), vertices_);
    verticesFor_ = position_;
    verticesDriver_ = driver_;
  }
  return vertices_;
}

const persona::RgbImage& PreviewSession::avatarImage(int width, int height) {
  if (!in_) return avatarImage_;
  width = std::max(16, width);
  height = std::max(16, height);
  if (!renderer_ || rendererWidth_ != width || rendererHeight_ != height) {
    const auto& a = in_->avatar;
    renderer_ = std::make_unique<persona::avatar::AvatarRenderer>(
        a.avatar, persona::avatar::faceCamera(a.avatar, a.binding, width, height), width, height);
    rendererWidth_ = width;
    rendererHeight_ = height;
  }
  renderer_->render(avatarVertices(), avatarImage_);
  return avatarImage_;
}

QString PreviewSession::redrivePath(const QString& keyframesFile, int videoFrame) {
  QString stem = keyframesFile;
  for (const QString& ext : {QStringLiteral(".keyframes.json"), QStringLiteral(".json")})
    if (stem.endsWith(ext)) {
      stem.chop(ext.size());
      break;
    }
  const int at = stem.lastIndexOf(QStringLiteral(".neutral-"));
  if (at > stem.lastIndexOf(QLatin1Char('/'))) stem.truncate(at);
  return stem + QStringLiteral(".neutral-%1.keyframes.json").arg(videoFrame);
}

bool PreviewSession::redriveWithNeutral(int videoFrame) {
  if (!in_) return false;
  if (in_->modelFile.isEmpty()) {
    emit review_->message(ReviewSession::Error,
                          tr("cannot drive again: no model for %1 (add the model it was built "
                             "with to the workspace)")
                              .arg(in_->personaFile));
    return false;
  }
  persona::DriveOptions o;
  o.face = in_->keyframes.face;
  o.neutral.kind = persona::NeutralChoice::Kind::Frame;
  o.neutral.frame = videoFrame;
  o.match = in_->keyframes.match;
  o.smoothWindow = in_->keyframes.smoothWindow;  // as the keyframes were driven
  o.registration = in_->keyframes.registration;
  // A recovered shape is recovered again from the same track; otherwise K0's, as it was (a
  // file written before shapes, or driven with --shape standard, records none).
  o.shape = in_->keyframes.userShape.recovered ? persona::ShapeSource::Auto
                                               : persona::ShapeSource::Standard;
  o.personaPath = in_->personaFile.toStdString();
  o.trackPath = in_->trackFile.toStdString();
  const QString out = redrivePath(in_->keyframesFile, videoFrame);
  const std::optional<persona::TrackCorrections> corrections = in_->keyframes.corrections;
  const fs::path model = toPath(in_->modelFile), personaFile = toPath(in_->personaFile),
                 track = toPath(in_->trackFile), outPath = toPath(out);
  return review_->tasks()->start(
      tr("Drive with user neutral frame %1").arg(videoFrame),
      [=](const persona::Progress& progress) -> std::any {
        // The same call as persona drive, on the track corrected as the keyframes record.
        const persona::DrivenFiles d = persona::driveFromFiles(
            model, personaFile, track, o, progress, corrections ? &*corrections : nullptr);
        persona::writeKeyframes(outPath, d.result);
        return d.result.warnings;
      },
      [this, out](std::any result) {
        for (const auto& w : std::any_cast<std::vector<std::string>>(result))
          emit review_->message(ReviewSession::Warning, QString::fromStdString(w));
        review_->addSource(persona::SourceKind::Keyframes, out);
        emit keyframesAdded(out);
        loadNow(out);
      });
}

bool PreviewSession::exportPreview(const QString& out,
                                   const persona::avatar::PreviewOptions& options) {
  if (!in_) return false;
  // The job works on its own copy: the session may load other inputs meanwhile.
  auto in = std::make_shared<PreviewInputs>(*in_);
  const fs::path outPath = toPath(out);
  return review_->tasks()->start(
      tr("Export preview %1").arg(out),
      [in, outPath, options](const persona::Progress& progress) -> std::any {
        persona::avatar::PreviewInputs pi;
        pi.persona = &in->persona;
        pi.keyframes = &in->keyframes;
        pi.userTrack = &in->track;
        pi.userVideo = toPath(in->userVideo);
        pi.actorVideo = toPath(in->actorVideo);
        pi.avatar = &in->avatar;
        return persona::avatar::writePreview(pi, outPath, options, progress);
      },
      [this, out](std::any result) {
        const auto s = std::any_cast<persona::avatar::PreviewSummary>(result);
        emit review_->message(ReviewSession::Info, tr("wrote %1 preview frame(s) of %2×%3 to %4")
                                                       .arg(s.frames)
                                                       .arg(s.width)
                                                       .arg(s.height)
                                                       .arg(out));
        emit exported(out, s.frames);
      });
}

}  // namespace studio
