#include "persona/track/filter.h"

#include <cmath>
#include <numbers>

#include "persona/core/error.h"

namespace persona {

void OneEuroOptions::check() const {
  PERSONA_CHECK_OPTION(minCutoff, minCutoff > 0, "must be positive");
  PERSONA_CHECK_OPTION(beta, beta >= 0, "must not be negative");
  PERSONA_CHECK_OPTION(derivativeCutoff, derivativeCutoff > 0, "must be positive");
}

namespace {
double alpha(double cutoff, double dt) {
  const double tau = 1.0 / (2 * std::numbers::pi * cutoff);
  return 1.0 / (1.0 + tau / dt);
}

struct OneEuro {
  bool started = false;
  double x = 0, dx = 0;
  double filter(double value, double dt, const OneEuroOptions& o) {
    if (!started) {
      started = true;
      x = value;
      dx = 0;
      return x;
    }
    const double rawDx = (value - x) / dt;
    dx += alpha(o.derivativeCutoff, dt) * (rawDx - dx);
    const double cutoff = o.minCutoff + o.beta * std::abs(dx);
    x += alpha(cutoff, dt) * (value - x);
    return x;
  }
};
}  // namespace

Track smoothTrack(const Track& track, const OneEuroOptions& o) {
  o.check();
  Track out = track;
  const double fps = track.video.fps > 0 ? track.video.fps : 30.0;
  for (FaceTrack& face : out.faces) {
    std::vector<OneEuro> filters(2 * ibug::kCount);
    int last = -2;
    double lastTime = 0;
    for (TrackFrame& f : face.frames) {
      if (!f.success || f.points.size() != static_cast<std::size_t>(ibug::kCount)) {
        last = -2;
        continue;
      }
      if (f.index != last + 1) filters.assign(2 * ibug::kCount, OneEuro{});
      double dt = f.time - lastTime;
      if (!(dt > 0)) dt = 1.0 / fps;
      for (int i = 0; i < ibug::kCount; ++i) {
        f.points[i].x() = filters[2 * i].filter(f.points[i].x(), dt, o);
        f.points[i].y() = filters[2 * i + 1].filter(f.points[i].y(), dt, o);
      }
      last = f.index;
      lastTime = f.time;
    }
  }
  return out;
}

std::vector<FaceStats> trackStats(const Track& track) {
  std::vector<FaceStats> out;
  for (const FaceTrack& face : track.faces) {
    FaceStats s;
    s.id = face.id;
    s.label = face.label;
    s.frames = static_cast<int>(face.frames.size());
    double conf = 0, jitter = 0;
    for (std::size_t i = 0; i < face.frames.size(); ++i) {
      const TrackFrame& f = face.frames[i];
      if (!f.success) continue;
      ++s.success;
      conf += f.confidence;
      (f.source == FrameSource::Detected   ? s.detected
       : f.source == FrameSource::Followed ? s.followed
                                           : s.imported)++;
      if (i == 0 || i + 1 >= face.frames.size()) continue;
      const TrackFrame& a = face.frames[i - 1];
      const TrackFrame& b = face.frames[i + 1];
      if (!a.success || !b.success || a.index != f.index - 1 || b.index != f.index + 1) continue;
      const double iod = ibug::outerEyeDistance(f.points);
      if (!(iod > 1e-9)) continue;
      double sum = 0;
      for (int k = 0; k < ibug::kCount; ++k)
        sum += (a.points[k] - 2 * f.points[k] + b.points[k]).norm();
      jitter += 100.0 * sum / ibug::kCount / iod;
      ++s.jitterSamples;
    }
    s.successRate = s.frames ? static_cast<double>(s.success) / s.frames : 0.0;
    s.meanConfidence = s.success ? conf / s.success : 0.0;
    s.jitter = s.jitterSamples ? jitter / s.jitterSamples : 0.0;
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace persona
