#include "pipeline.h"

#include <algorithm>
#include <any>
#include <filesystem>

#include "persona/core/error.h"
#include "persona/learn/train_work.h"
#include "persona/track/track.h"
#include "review_session.h"
#include "task_runner.h"

namespace studio {

namespace {
std::filesystem::path toPath(const QString& s) { return std::filesystem::path(s.toStdString()); }
QString qs(const std::string& s) { return QString::fromStdString(s); }
QString percent(double v) { return QString::number(100.0 * v, 'f', 1) + QStringLiteral(" %"); }
}  // namespace

QString toDisplay(PipelineJob::State s) {
  switch (s) {
    case PipelineJob::Running:
      return QStringLiteral("running");
    case PipelineJob::Finished:
      return QStringLiteral("finished");
    case PipelineJob::Failed:
      return QStringLiteral("failed");
    case PipelineJob::Cancelled:
      return QStringLiteral("cancelled");
  }
  return {};
}

Pipeline::Pipeline(ReviewSession* session, QObject* parent)
    : QObject(parent), session_(session), tasks_(new TaskRunner(this)) {
  connect(tasks_, &TaskRunner::progress, this, [this](double, const QString& message) {
    // The log keeps each step once, not every fraction.
    if (running_ && !message.isEmpty() && message != lastProgress_) {
      lastProgress_ = message;
      log(running_, message);
    }
  });
  auto end = [this](PipelineJob::State state, const QString& line, int level) {
    if (!running_) return;
    const int id = running_;
    running_ = 0;
    if (PipelineJob* j = find(id)) j->state = state;
    log(id, line, level);
    emit jobEnded(id, state);
    emit jobsChanged();
  };
  connect(tasks_, &TaskRunner::finished, this,
          [end](const QString&) { end(PipelineJob::Finished, QStringLiteral("finished"), 0); });
  connect(tasks_, &TaskRunner::failed, this, [end](const QString&, const QString& message) {
    end(PipelineJob::Failed, QStringLiteral("failed: %1").arg(message), ReviewSession::Error);
  });
  connect(tasks_, &TaskRunner::cancelled, this, [end](const QString&) {
    end(PipelineJob::Cancelled, QStringLiteral("cancelled: nothing written"),
        ReviewSession::Warning);
  });
  connect(session_, &ReviewSession::workspaceChanged, this, &Pipeline::sourcesChanged);
  // A source added elsewhere (File ▸ Add to workspace): ReviewSession::addSource says
  // "added KIND PATH".
  connect(session_, &ReviewSession::message, this, [this](int level, const QString& text) {
    if (level == ReviewSession::Info && text.startsWith(QStringLiteral("added ")))
      emit sourcesChanged();
  });
}

Pipeline::~Pipeline() {
  tasks_->cancel();
  tasks_->wait();
}

bool Pipeline::busy() const { return tasks_->busy(); }
void Pipeline::cancel() { tasks_->cancel(); }

PipelineJob* Pipeline::find(int id) {
  for (auto& j : jobs_)
    if (j.id == id) return &j;
  return nullptr;
}

const PipelineJob* Pipeline::job(int id) const {
  for (const auto& j : jobs_)
    if (j.id == id) return &j;
  return nullptr;
}

void Pipeline::log(int id, const QString& line, int level) {
  PipelineJob* j = find(id);
  if (!j) return;
  j->log << line;
  emit jobLogged(id, line);
  emit session_->message(level, QStringLiteral("[%1] %2").arg(j->title, line));
}

QString Pipeline::workFolder() const {
  const auto* ws = session_->workspace();
  if (!ws) return {};
  const auto folders = ws->sources(persona::SourceKind::WorkFolder);
  return folders.empty() ? QString() : qs(folders.front().string());
}

bool Pipeline::start(const QString& title, std::optional<persona::SourceKind> kind,
                     const QString& output, Work work, Done done) {
  if (!session_->hasWorkspace()) {
    emit session_->message(ReviewSession::Error,
                           QStringLiteral("%1: open or create a workspace first").arg(title));
    return false;
  }
  if (tasks_->busy()) {
    emit session_->message(ReviewSession::Warning,
                           QStringLiteral("%1: another pipeline job is running").arg(title));
    return false;
  }
  PipelineJob j;
  j.id = jobs_.empty() ? 1 : jobs_.back().id + 1;
  j.title = title;
  jobs_.push_back(j);
  running_ = j.id;
  lastProgress_.clear();
  const int id = j.id;
  const bool started =
      tasks_->start(title, std::move(work), [this, id, kind, output, done](std::any value) {
        for (const QString& line : done(std::move(value))) log(id, line);
        if (kind) {
          if (PipelineJob* job = find(id)) job->output = output;
          session_->addSource(*kind, output);
          emit sourcesChanged();
        }
      });
  emit jobsChanged();
  log(id, QStringLiteral("started"));
  return started;
}

bool Pipeline::train(const QString& workFolder, const QString& modelFile, const QString& reportDir,
                     const persona::TrainOptions& options) {
  const auto work = toPath(workFolder), model = toPath(modelFile), report = toPath(reportDir);
  return start(
      QStringLiteral("Train %1").arg(qs(model.filename().string())), persona::SourceKind::Model,
      modelFile,
      [work, model, report, options](const persona::Progress& p) -> std::any {
        persona::WorkFolderTraining t = persona::trainWorkFolder(work, options, p);
        p.throwIfCancelled();
        persona::writeTrainOutputs(t.result, model, report);
        return t;
      },
      [](std::any v) {
        const auto& t = std::any_cast<const persona::WorkFolderTraining&>(v);
        QStringList lines;
        for (const auto& w : t.warnings) lines << QStringLiteral("warning: ") + qs(w);
        for (const auto& e : t.readErrors) lines << QStringLiteral("error: ") + qs(e);
        for (const auto& n : t.result.report.notes) lines << QStringLiteral("note: ") + qs(n);
        lines << QStringLiteral("trained on %1 scans").arg(t.result.report.scans);
        for (const auto& e : t.result.report.components)
          lines << QStringLiteral("%1: %2 classes, PCA %3, held-out %4 (level %5)")
                       .arg(qs(e.component))
                       .arg(e.classes.size())
                       .arg(e.pcaDimensions)
                       .arg(e.evaluated() ? percent(e.accuracy) : QStringLiteral("-"),
                            percent(persona::acceptanceLevel(e.component)));
        return lines;
      });
}

bool Pipeline::detectFaces(const QString& video, int frame, const persona::TrackerChoice& tracker) {
  const auto file = toPath(video);
  return start(
      QStringLiteral("Faces in frame %1 of %2").arg(frame).arg(qs(file.filename().string())),
      std::nullopt, {},
      [file, frame, tracker](const persona::Progress& p) -> std::any {
        return persona::detectFaces(file, frame, tracker, p);
      },
      [this](std::any v) {
        faces_ = std::any_cast<persona::FrameFaces>(std::move(v));
        emit facesDetected();
        return QStringList{QStringLiteral("%1 faces").arg(faces_.faces.size())};
      });
}

bool Pipeline::track(const QString& video, const QString& trackFile,
                     const persona::TrackerChoice& tracker, const persona::TrackOptions& options) {
  const auto in = toPath(video), out = toPath(trackFile);
  return start(
      QStringLiteral("Track %1").arg(qs(in.filename().string())), persona::SourceKind::Track,
      trackFile,
      [in, out, tracker, options](const persona::Progress& p) -> std::any {
        persona::VideoTracking t = persona::trackVideo(in, tracker, options, p);
        if (t.stats.cancelled) throw persona::Cancelled();
        persona::writeTrack(out, t.track);
        return t;
      },
      [](std::any v) {
        const auto& t = std::any_cast<const persona::VideoTracking&>(v);
        QStringList lines;
        for (const auto& f : t.track.faces)
          lines << QStringLiteral("%1: %2/%3 frames with landmarks")
                       .arg(qs(f.label))
                       .arg(f.successCount())
                       .arg(f.frames.size());
        if (!t.stats.error.empty())
          lines << QStringLiteral("warning: %1; the %2 frames done are kept")
                       .arg(qs(t.stats.error))
                       .arg(t.stats.frames);
        return lines;
      });
}

bool Pipeline::estimateNeutral(const QString& trackFile, const QString& modelFile, int face,
                               const persona::NeutralChoice& choice, persona::Registration mode) {
  const auto track = toPath(trackFile), model = toPath(modelFile);
  return start(
      QStringLiteral("Neutral of %1").arg(qs(track.filename().string())), std::nullopt, {},
      [track, model, face, choice, mode](const persona::Progress&) -> std::any {
        const persona::Track t = persona::readTrack(track);
        const persona::Points2 reference =
            model.empty() ? persona::standardReference() : persona::readModel(model).reference;
        return persona::estimateTrackNeutrals(t, track.string(), reference, face, choice, mode);
      },
      [this](std::any v) {
        neutrals_ = std::any_cast<std::vector<persona::FaceNeutral>>(std::move(v));
        QStringList lines;
        for (const auto& f : neutrals_) {
          if (!f.estimate) {
            lines << QStringLiteral("warning: face %1 has no tracked frame").arg(f.id);
            continue;
          }
          const auto& n = *f.estimate;
          if (!n.warning.empty()) lines << QStringLiteral("warning: ") + qs(n.warning);
          QStringList frames;
          for (int i : n.info.frames) frames << QString::number(i);
          lines << QStringLiteral("face %1: %2 neutral from frames %3; confidence %4%5")
                       .arg(f.id)
                       .arg(qs(n.info.rule), frames.join(QStringLiteral(", ")))
                       .arg(n.confidence, 0, 'f', 2)
                       .arg(n.plausible ? QString() : QStringLiteral("; NOT a plausible neutral"));
        }
        emit neutralsChanged();
        return lines;
      });
}

std::optional<persona::TrackCorrections> Pipeline::trackCorrections(
    const std::filesystem::path& track) const {
  const auto* ws = session_->workspace();
  if (!ws) return std::nullopt;
  std::optional<persona::Track> current;
  try {
    current = persona::readTrack(track);
  } catch (const std::exception&) {
    return std::nullopt;  // the job reads the track again and reports what is wrong with it
  }
  std::vector<std::string> stale;
  persona::TrackCorrections c = ws->currentTrackCorrections(track, *current, &stale);
  for (const auto& s : stale)
    emit session_->message(
        ReviewSession::Warning,
        QStringLiteral("%1: correction left out, %2").arg(qs(track.string()), qs(s)));
  if (c.points.empty()) return std::nullopt;
  return c;
}

bool Pipeline::build(const QString& modelFile, const QString& trackFile, const QString& personaFile,
                     const persona::BuildOptions& options) {
  const auto model = toPath(modelFile), track = toPath(trackFile), out = toPath(personaFile);
  const auto corrections = trackCorrections(track);
  return start(
      QStringLiteral("Build %1").arg(qs(out.filename().string())), persona::SourceKind::Persona,
      personaFile,
      [model, track, out, options, corrections](const persona::Progress& p) -> std::any {
        persona::BuildResult r = persona::buildPersonaFromFiles(
            model, track, options, p, corrections ? &*corrections : nullptr);
        p.throwIfCancelled();
        persona::writePersona(out, r.persona);
        return r;
      },
      [](std::any v) {
        const auto& r = std::any_cast<const persona::BuildResult&>(v);
        QStringList lines;
        for (const auto& w : r.warnings) lines << QStringLiteral("warning: ") + qs(w);
        lines << QStringLiteral("neutral depth: ") + qs(persona::describeShape(r.persona.shape));
        lines << QStringLiteral("%1 masks, %2 removed by pruning")
                     .arg(r.persona.maskCount())
                     .arg(r.removed.size());
        return lines;
      });
}

bool Pipeline::drive(const QString& modelFile, const QString& personaFile, const QString& trackFile,
                     const QString& keyframesFile, const persona::DriveOptions& options) {
  const auto model = toPath(modelFile), persona = toPath(personaFile), track = toPath(trackFile),
             out = toPath(keyframesFile);
  const auto corrections = trackCorrections(track);
  return start(
      QStringLiteral("Drive %1").arg(qs(out.filename().string())), persona::SourceKind::Keyframes,
      keyframesFile,
      [model, persona, track, out, options, corrections](const persona::Progress& p) -> std::any {
        persona::DrivenFiles d = persona::driveFromFiles(model, persona, track, options, p,
                                                         corrections ? &*corrections : nullptr);
        p.throwIfCancelled();
        persona::writeKeyframes(out, d.result);
        return d.result;
      },
      [](std::any v) {
        const auto& r = std::any_cast<const persona::DriveResult&>(v);
        QStringList lines;
        for (const auto& w : r.warnings) lines << QStringLiteral("warning: ") + qs(w);
        lines << QStringLiteral("the user's neutral depth: ") +
                     qs(persona::describeShape(r.userShape));
        lines << QStringLiteral("%1 frames, %2 keyframes")
                     .arg(r.frames.size())
                     .arg(r.keyframeCount());
        return lines;
      });
}

std::vector<PipelineSource> Pipeline::sources() const {
  std::vector<PipelineSource> out;
  const auto* ws = session_->workspace();
  if (!ws) return out;
  std::string modelIdentity;  // of the newest model that reads
  for (const auto kind : {persona::SourceKind::Model, persona::SourceKind::Track,
                          persona::SourceKind::Persona, persona::SourceKind::Keyframes}) {
    for (const auto& path : ws->sources(kind)) {
      PipelineSource s;
      s.kind = kind;
      s.path = qs(path.string());
      std::error_code ec;
      s.present = std::filesystem::is_regular_file(path, ec);
      if (!s.present) {
        s.state = QStringLiteral("missing");
        out.push_back(s);
        continue;
      }
      try {
        switch (kind) {
          case persona::SourceKind::Model: {
            const persona::Model m = persona::readModel(path);
            modelIdentity = persona::modelIdentity(m);
            s.state = QStringLiteral("%1 components, %2 scans")
                          .arg(m.components.size())
                          .arg(m.provenance.scanCount);
            break;
          }
          case persona::SourceKind::Track: {
            const persona::Track t = persona::readTrack(path);
            int frames = 0;
            for (const auto& f : t.faces) frames = std::max<int>(frames, f.frames.size());
            s.state = QStringLiteral("%1 faces, %2 frames").arg(t.faces.size()).arg(frames);
            break;
          }
          case persona::SourceKind::Persona: {
            const persona::Persona p = persona::readPersona(path);
            s.state =
                QStringLiteral("%1 masks; %2")
                    .arg(p.maskCount())
                    .arg(modelIdentity.empty()              ? QStringLiteral("no model")
                         : p.modelIdentity == modelIdentity ? QStringLiteral("this model")
                                                            : QStringLiteral("another model"));
            break;
          }
          default: {
            const persona::KeyframesSummary k = persona::readKeyframesSummary(path);
            s.state = QStringLiteral("%1 keyframes of %2 frames").arg(k.keyframes).arg(k.frames);
            break;
          }
        }
      } catch (const std::exception& e) {
        s.state = QStringLiteral("unreadable: %1").arg(QString::fromUtf8(e.what()));
      }
      out.push_back(s);
    }
  }
  return out;
}

}  // namespace studio
