#include "persona/persona/neutral.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "persona/core/error.h"
#include "persona/learn/model.h"

namespace persona {

namespace {
double median(std::vector<double>& v) {
  const std::size_t n = v.size();
  std::nth_element(v.begin(), v.begin() + n / 2, v.end());
  const double hi = v[n / 2];
  if (n % 2) return hi;
  const double lo = *std::max_element(v.begin(), v.begin() + n / 2);
  return 0.5 * (lo + hi);
}

// Per-point median (x and y separately) of some frames.
Points2 medianShape(const std::vector<const Points2*>& frames) {
  Points2 out(ibug::kCount, Point2::Zero());
  std::vector<double> xs(frames.size()), ys(frames.size());
  for (int i = 0; i < ibug::kCount; ++i) {
    for (std::size_t k = 0; k < frames.size(); ++k) {
      xs[k] = (*frames[k])[i].x();
      ys[k] = (*frames[k])[i].y();
    }
    out[i] = Point2(median(xs), median(ys));
  }
  return out;
}

double rmsDistance(const Points2& a, const Points2& b) {
  double s = 0;
  for (int i = 0; i < ibug::kCount; ++i) s += (a[i] - b[i]).squaredNorm();
  return std::sqrt(s / ibug::kCount);
}

double meanDistance(const Points2& a, const Points2& b) {
  double s = 0;
  for (int i = 0; i < ibug::kCount; ++i) s += (a[i] - b[i]).norm();
  return s / ibug::kCount;
}

// "3, 5-9, 12"
std::string frameList(const std::vector<int>& frames) {
  std::string out;
  for (std::size_t i = 0; i < frames.size();) {
    std::size_t j = i;
    while (j + 1 < frames.size() && frames[j + 1] == frames[j] + 1) ++j;
    if (!out.empty()) out += ", ";
    out += std::to_string(frames[i]);
    if (j > i) out += "-" + std::to_string(frames[j]);
    i = j + 1;
  }
  return out;
}

double clamp01(double v) { return std::clamp(v, 0.0, 1.0); }
}  // namespace

std::string_view toString(Registration r) { return r == Registration::Pose3D ? "3d" : "2d"; }

Registration registrationFromString(std::string_view s) {
  if (s == "2d") return Registration::Image2D;
  if (s == "3d") return Registration::Pose3D;
  throw InvalidArgument("registration must be '2d' or '3d', not '" + std::string(s) + "'");
}

RegisteredFace registerFace(const FaceTrack& face, const VideoInfo& video, const Points2& reference,
                            Registration mode, const Points3* head) {
  RegisteredFace r;
  r.mode = mode;
  r.points.resize(face.frames.size());
  r.pose.resize(face.frames.size());
  r.poseEstimated.assign(face.frames.size(), false);
  const HeadRotation* previous = nullptr;
  for (std::size_t f = 0; f < face.frames.size(); ++f) {
    const TrackFrame& t = face.frames[f];
    if (!t.success) {
      previous = nullptr;
      continue;
    }
    if (mode == Registration::Pose3D) {
      if (t.pose) {
        r.pose[f] = HeadRotation::fromEulerXYZ(
            t.pose->rotation, t.pose->translation.value_or(Eigen::Vector3d::Zero()));
      } else {
        r.pose[f] =
            estimateHeadPose(t.points, PinholeCamera::forImage(video.width, video.height, t.points),
                             previous, PoseFit::Orthographic, head);
        r.poseEstimated[f] = r.pose[f].has_value();
      }
      previous = r.pose[f] ? &*r.pose[f] : nullptr;
    }
    r.points[f] = r.pose[f] ? toReferenceFrame3D(t.points, *r.pose[f], reference, head)
                            : toReferenceFrame(t.points, reference);
  }
  return r;
}

NeutralEstimate estimateNeutral(const FaceTrack& face, const Points2& reference,
                                const NeutralChoice& choice, double maxSpread) {
  return estimateNeutral(face, registerFace(face, {}, reference, Registration::Image2D), choice,
                         maxSpread);
}

NeutralEstimate estimateNeutral(const FaceTrack& face, const RegisteredFace& reg,
                                const NeutralChoice& choice, double maxSpread,
                                const AutoNeutralOptions& ao) {
  NeutralEstimate e;
  const std::string who = "face " + std::to_string(face.id);
  const std::size_t n = face.frames.size();
  if (choice.kind == NeutralChoice::Kind::Frame) {
    const TrackFrame* f = face.find(choice.frame);
    if (!f)
      throw InvalidArgument("neutral frame " + std::to_string(choice.frame) +
                            " is not in the track of " + who);
    if (!f->success)
      throw InvalidArgument("neutral frame " + std::to_string(choice.frame) + " of " + who +
                            " has no landmarks (the tracker failed on it)");
    e.info.rule = "frame";
    e.info.frames = {f->index};
    e.info.points = reg.points[static_cast<std::size_t>(f - face.frames.data())];
    const double eyes = ibug::outerEyeDistance(e.info.points);
    e.lipGap = eyes > 0 ? 100.0 * ibug::innerLipGap(e.info.points) / eyes : 0.0;
    return e;
  }
  const auto first = std::find_if(face.frames.begin(), face.frames.end(),
                                  [](const TrackFrame& f) { return f.success; });
  if (first == face.frames.end())
    throw InvalidArgument(who + " has no tracked frame to take the neutral from");

  if (choice.kind == NeutralChoice::Kind::FirstSecond) {
    const double end = first->time + 1.0 - 1e-9;
    std::vector<const Points2*> window;
    for (std::size_t k = 0; k < n; ++k) {
      const TrackFrame& f = face.frames[k];
      if (f.time >= end) break;
      if (!f.success) continue;
      window.push_back(&reg.points[k]);
      e.info.frames.push_back(f.index);
    }
    e.info.rule = "first-second";
    e.info.points = medianShape(window);
    const double eyes = ibug::outerEyeDistance(e.info.points);
    e.lipGap = eyes > 0 ? 100.0 * ibug::innerLipGap(e.info.points) / eyes : 0.0;
    for (std::size_t k = 0; k < window.size(); ++k) {
      double worst = 0;
      for (int i = 0; i < ibug::kCount; ++i)
        worst = std::max(worst, ((*window[k])[i] - e.info.points[i]).norm());
      const double pct = eyes > 0 ? 100.0 * worst / eyes : 0.0;
      e.spread = std::max(e.spread, pct);
      if (pct > maxSpread) e.unsteadyFrames.push_back(e.info.frames[k]);
    }
    if (!e.unsteadyFrames.empty()) {
      char b[160];
      std::snprintf(
          b, sizeof b,
          "have points up to %.1f %% of the eye-corner distance from their median (limit %.1f %%)",
          e.spread, maxSpread);
      e.warning = "the first second of " + who + " is not a steady neutral: frames " +
                  frameList(e.unsteadyFrames) + " " + b +
                  "; choose a neutral frame, or the automatic neutral (auto)";
    }
    return e;
  }

  // Auto: the most closed-mouth windows, the calmest of them, and of those the one nearest
  // the median shape.
  std::vector<const Points2*> all;
  for (std::size_t k = 0; k < n; ++k)
    if (face.frames[k].success) all.push_back(&reg.points[k]);
  const Points2 med = medianShape(all);
  const double eyes = ibug::outerEyeDistance(med);
  const double unit = eyes > 0 ? 100.0 / eyes : 0.0;  // mm → % of the eye-corner distance
  // Per frame: motion from the previous frame (NaN without a tracked predecessor) and
  // distance to the median.
  std::vector<double> motion(n, std::numeric_limits<double>::quiet_NaN()), dist(n, 0.0),
      gap(n, 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    if (!face.frames[k].success) continue;
    dist[k] = unit * rmsDistance(reg.points[k], med);
    gap[k] = unit * ibug::innerLipGap(reg.points[k]);
    if (k > 0 && face.frames[k - 1].success && face.frames[k - 1].index + 1 == face.frames[k].index)
      motion[k] = unit * meanDistance(reg.points[k], reg.points[k - 1]);
  }
  struct Window {
    std::size_t begin, end;  // [begin, end) into face.frames
    double motion, distance, gap;
  };
  std::vector<Window> windows;
  for (std::size_t s = 0; s < n; ++s) {
    if (!face.frames[s].success) continue;
    std::size_t e2 = s + 1;
    bool whole = false;
    while (e2 < n && face.frames[e2].success && !std::isnan(motion[e2])) {
      if (face.frames[e2].time - face.frames[s].time >= ao.window - 1e-9) {
        whole = true;
        break;
      }
      ++e2;
    }
    if (!whole) continue;
    Window w{s, e2, 0.0, 0.0, 0.0};
    for (std::size_t k = s; k < e2; ++k) {
      w.distance += dist[k];
      w.gap += gap[k];
      if (k > s) w.motion += motion[k];
    }
    w.distance /= double(e2 - s);
    w.gap /= double(e2 - s);
    w.motion = e2 - s > 1 ? w.motion / double(e2 - s - 1) : 0.0;
    windows.push_back(w);
  }
  if (windows.empty()) {
    // Never tracked for a whole window: single frames, motion unknown (taken as 0).
    for (std::size_t s = 0; s < n; ++s)
      if (face.frames[s].success) windows.push_back({s, s + 1, 0.0, dist[s], gap[s]});
  }
  // The value at quantile 'q' of some windows' 'field'.
  auto quantile = [](const std::vector<Window>& ws, double Window::*field, double q) {
    std::vector<double> v;
    for (const auto& w : ws) v.push_back(w.*field);
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1,
                      static_cast<std::size_t>(std::floor(q * double(v.size() - 1))))];
  };
  // The most closed-mouth windows, of them the calmest, of those the nearest the median.
  const double closed = quantile(windows, &Window::gap, ao.closedQuantile);
  std::vector<Window> candidates;
  for (const auto& w : windows)
    if (w.gap <= closed) candidates.push_back(w);
  const double calm = quantile(candidates, &Window::motion, ao.calmQuantile);
  const Window* best = nullptr;
  for (const auto& w : candidates)
    if (w.motion <= calm && (!best || w.distance < best->distance)) best = &w;
  std::vector<const Points2*> chosen;
  for (std::size_t k = best->begin; k < best->end; ++k) {
    chosen.push_back(&reg.points[k]);
    e.info.frames.push_back(face.frames[k].index);
  }
  e.info.rule = "auto";
  e.info.points = medianShape(chosen);
  e.motion = best->motion;
  e.distance = best->distance;
  const double ownEyes = ibug::outerEyeDistance(e.info.points);
  e.lipGap = ownEyes > 0 ? 100.0 * ibug::innerLipGap(e.info.points) / ownEyes : 0.0;
  e.confidence = clamp01(1.0 - e.lipGap / ao.maxLipGap) * clamp01(1.0 - e.motion / ao.maxMotion) *
                 clamp01(1.0 - e.distance / ao.maxDistance);
  e.plausible = e.lipGap <= ao.maxLipGap && e.motion <= ao.maxMotion;
  if (!e.plausible) {
    char b[240];
    std::snprintf(
        b, sizeof b,
        "its closed-mouth, calm window nearest its median shape (frames %s) has the inner lips "
        "%.1f %% of the eye-corner distance apart (limit %.1f %%) and moves %.2f %% per "
        "frame (limit %.2f %%)",
        frameList(e.info.frames).c_str(), e.lipGap, ao.maxLipGap, e.motion, ao.maxMotion);
    e.warning = who + " has no plausible neutral frame: " + b + "; using frame " +
                std::to_string(e.info.frames[e.info.frames.size() / 2]) +
                " and its window anyway; choose a neutral frame";
  }
  return e;
}

}  // namespace persona
