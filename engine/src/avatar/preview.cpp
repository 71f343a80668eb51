#include "persona/avatar/preview.h"

#include <chrono>
#include <cstdio>
#include <map>
#include <opencv2/imgproc.hpp>
#include <set>

#include "persona/avatar/render.h"
#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/core/text.h"
#include "persona/mask/mask_topology.h"
#include "persona/track/follow.h"
#include "persona/track/overlay.h"
#include "persona/track/video_writer.h"

namespace persona::avatar {

void PreviewOptions::check() const {
  PERSONA_CHECK_OPTION(paneHeight, paneHeight >= 64 && paneHeight <= 2160, "must be in 64..2160");
  PERSONA_CHECK_OPTION(blend, blend >= 0, "must not be negative");
}

namespace {
cv::Mat wrap(RgbImage& img) { return cv::Mat(img.height, img.width, CV_8UC3, img.rgb.data()); }

// Scales `src` to `dst` (already sized) and returns it.
void scaleInto(RgbImage& src, cv::Mat dst) {
  cv::resize(wrap(src), dst, dst.size(), 0, 0, cv::INTER_AREA);
}

// Text with a dark outline, readable on any background.
void label(cv::Mat& m, const std::string& s, int x, int y, double scale = 0.45,
           const cv::Scalar& colour = {255, 255, 255}) {
  cv::putText(m, s, {x, y}, cv::FONT_HERSHEY_SIMPLEX, scale, {0, 0, 0}, 3, cv::LINE_AA);
  cv::putText(m, s, {x, y}, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
}

cv::Scalar classColour(const std::string& c) {
  const auto v = previewClassColour(c);
  return {static_cast<double>(v[0]), static_cast<double>(v[1]), static_cast<double>(v[2])};
}

}  // namespace

std::string userComponentLine(const DriveResult& kf, std::size_t i, std::size_t k) {
  const DrivenFrame& f = kf.frames.at(i);
  std::string s = kf.components.at(k) + ": ";
  if (!f.tracked || k >= f.components.size()) return s + "not tracked";
  const DrivenComponent& c = f.components[k];
  if (c.label.empty()) return s + "unknown";
  char score[16];
  std::snprintf(score, sizeof score, " %.2f", c.score);
  return s + c.label + score + (c.matched() ? "" : " (no mask)");
}

std::array<unsigned char, 3> previewClassColour(const std::string& label) {
  const std::uint64_t h = text::fnv1a64(label);
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(static_cast<double>(h % 180), 170, 220)), rgb;
  cv::cvtColor(hsv, rgb, cv::COLOR_HSV2RGB);
  const cv::Vec3b v = rgb.at<cv::Vec3b>(0, 0);
  return {v[0], v[1], v[2]};
}

PreviewPlan planPreview(const DriveResult& kf, const Persona& persona, int blend, bool userMasks) {
  const std::size_t n = kf.frames.size(), nc = kf.components.size();
  PreviewPlan plan;
  plan.frames.resize(n);
  std::vector<DenseFrame> dense = densify(kf, persona, blend);
  std::vector<DenseFrame> denseUser;
  if (userMasks) {
    DriveResult ku = kf;
    for (auto& f : ku.frames)
      for (auto& c : f.components) {
        if (c.matched() && !c.userMask.empty())
          c.mask = c.userMask;
        else
          c.maskIndex = -1;
      }
    denseUser = densify(ku, persona, blend);
  }
  const Points3& k0 = MaskTopology::standard().neutral();
  auto retarget = [&](std::vector<DenseFrame>& frames, const Points3& rest) {
    for (auto& f : frames)
      for (std::size_t v = 0; v < f.face.size() && v < rest.size(); ++v)
        f.face[v] = k0[v] + (f.face[v] - rest[v]);
  };
  retarget(dense, persona.neutral.mask);
  if (!denseUser.empty()) {
    Points3 mean(k0.size(), Point3::Zero());
    for (const auto& f : denseUser)
      for (std::size_t v = 0; v < mean.size(); ++v) mean[v] += f.face[v];
    for (auto& m : mean) m /= static_cast<double>(denseUser.size());
    retarget(denseUser, mean);
  }
  for (std::size_t i = 0; i < n; ++i) {
    plan.frames[i].face = std::move(dense[i].face);
    if (!denseUser.empty()) plan.frames[i].userFace = std::move(denseUser[i].face);
  }

  // The actor pane's frame per user frame, from the mouth (else the first component).
  for (std::size_t k = 0; k < nc; ++k)
    if (kf.components[k] == "mouth") plan.lead = k;
  const std::size_t lead = plan.lead;
  auto matchedAt = [&](std::size_t i) {
    const auto& f = kf.frames[i];
    return f.tracked && nc > 0 && f.components[lead].matched();
  };
  auto choose = [&](PreviewFrame& p, std::size_t from, bool held) {
    const auto& c = kf.frames[from].components[lead];
    p.actorFrame = c.source.frame;
    p.actorClass = c.matchedClass;
    p.actorHeld = held;
    p.actorKeyframe = static_cast<int>(from);
  };
  int last = -1;
  for (std::size_t i = 0; i < n; ++i) {
    if (matchedAt(i)) last = static_cast<int>(i);
    if (last >= 0)
      choose(plan.frames[i], static_cast<std::size_t>(last), last != static_cast<int>(i));
  }
  int next = -1;  // frames before the first keyframe hold the first one
  for (std::size_t i = n; i-- > 0;) {
    if (matchedAt(i)) next = static_cast<int>(i);
    if (plan.frames[i].actorFrame < 0 && next >= 0)
      choose(plan.frames[i], static_cast<std::size_t>(next), true);
  }
  return plan;
}

PreviewSummary writePreview(const PreviewInputs& in, const std::filesystem::path& out,
                            const PreviewOptions& o, const Progress& progress) {
  o.check();
  const auto start = std::chrono::steady_clock::now();
  if (!in.persona || !in.keyframes || !in.userTrack || !in.avatar)
    throw InvalidArgument("the preview needs a Persona, keyframes, a user track and an avatar");
  const DriveResult& kf = *in.keyframes;
  const std::size_t n = kf.frames.size(), nc = kf.components.size();
  // Open the videos first: an unreadable one fails before anything is written.
  auto user = openVideo(in.userVideo);
  const VideoInfo ui = user->info();
  std::unique_ptr<FrameReader> actor;
  VideoInfo ai;
  if (!o.avatarOnly) {
    const std::filesystem::path av =
        in.actorVideo.empty() ? std::filesystem::path(in.persona->trackVideo) : in.actorVideo;
    if (av.empty())
      throw InvalidArgument("the Persona names no actor video: give the actor's video", {}, -1,
                            "actorVideo");
    actor = openVideo(av);
    ai = actor->info();
  }

  const PreviewPlan plan = planPreview(kf, *in.persona, o.blend, o.compareUserMask);
  const std::size_t lead = plan.lead;

  // Layout.
  const int H = o.paneHeight;
  auto even = [](int v) { return v + (v & 1); };
  const int userW =
      o.avatarOnly ? 0 : even(static_cast<int>(std::lround(H * double(ui.width) / ui.height)));
  const int actorW =
      o.avatarOnly ? 0 : even(static_cast<int>(std::lround(H * double(ai.width) / ai.height)));
  const int avatarW = H + (H & 1);
  const int panesW = userW + actorW + avatarW * (o.compareUserMask ? 2 : 1);
  const int rowH = 14, stripH = 8 + rowH * static_cast<int>(std::max<std::size_t>(nc, 1)) + 6;
  const int W = even(panesW), Ht = even(H + stripH);

  // The actor frames needed, decoded once and scaled to the pane.
  std::map<int, RgbImage> actorFrames;
  const std::set<int> wanted(o.frames.begin(), o.frames.end());
  auto isWanted = [&](int index) { return wanted.empty() || wanted.count(index) > 0; };
  if (actor) {
    std::set<int> need;
    for (std::size_t i = 0; i < n; ++i)
      if (plan.frames[i].actorFrame >= 0 && isWanted(kf.frames[i].index))
        need.insert(plan.frames[i].actorFrame);
    RgbImage frame;
    for (int index = 0; !need.empty() && index <= *need.rbegin() && actor->read(frame); ++index) {
      if (progress.cancelled()) throw Cancelled();
      if (!need.count(index)) continue;
      RgbImage small;
      small.width = actorW;
      small.height = H;
      small.rgb.resize(static_cast<std::size_t>(actorW) * H * 3);
      scaleInto(frame, wrap(small));
      actorFrames.emplace(index, std::move(small));
    }
  }

  const Deformer deformer(in.avatar->avatar, in.avatar->binding);
  AvatarRenderer renderer(
      in.avatar->avatar, faceCamera(in.avatar->avatar, in.avatar->binding, avatarW, H), avatarW, H);

  const bool asVideo = isVideoPath(out);
  std::unique_ptr<VideoFileWriter> writer;
  if (asVideo) {
    writer = std::make_unique<VideoFileWriter>(out, ui.fps > 0 ? ui.fps : 25.0, W, Ht);
  } else {
    ensureDirectory(out);
  }

  std::map<int, std::size_t> byIndex;
  for (std::size_t i = 0; i < n; ++i) byIndex[kf.frames[i].index] = i;
  const int lastIndex = n ? kf.frames.back().index : -1;
  int wantedTotal = 0;
  for (std::size_t i = 0; i < n; ++i) wantedTotal += isWanted(kf.frames[i].index);

  PreviewSummary summary;
  summary.width = W;
  summary.height = Ht;
  RgbImage frame, canvas, avatarImg;
  avatar::Vertices deformed;
  canvas.width = W;
  canvas.height = Ht;
  canvas.rgb.assign(static_cast<std::size_t>(W) * Ht * 3, 0);
  cv::Mat cm = wrap(canvas);
  for (int index = 0; index <= lastIndex; ++index) {
    if (!user->read(frame)) break;
    const auto it = byIndex.find(index);
    if (it == byIndex.end() || !isWanted(index)) continue;
    if (progress.cancelled()) {
      summary.cancelled = true;
      break;
    }
    const std::size_t i = it->second;
    const DrivenFrame& f = kf.frames[i];
    cm.setTo(cv::Scalar(24, 24, 28));
    int x = 0;
    if (!o.avatarOnly) {
      // User: landmarks and the classes of this frame.
      drawTrackFrame(frame, *in.userTrack, index);
      cv::Mat pane = cm(cv::Rect(x, 0, userW, H));
      scaleInto(frame, pane);
      label(pane, "user  frame " + std::to_string(index), 6, 16, 0.5);
      for (std::size_t k = 0; k < nc; ++k) {
        const DrivenComponent* c = f.tracked ? &f.components[k] : nullptr;
        cv::Scalar colour(200, 200, 200);
        if (c && c->matched())
          colour = classColour(c->matchedClass);
        else if (c && !c->label.empty())
          colour = 0.7 * classColour(c->label);
        label(pane, userComponentLine(kf, i, k), 6, 34 + 16 * static_cast<int>(k), 0.42, colour);
      }
      x += userW;
      // Actor: the source frame of the chosen mask.
      cv::Mat apane = cm(cv::Rect(x, 0, actorW, H));
      const PreviewFrame& ac = plan.frames[i];
      const auto af = actorFrames.find(ac.actorFrame);
      if (af != actorFrames.end()) {
        wrap(af->second).copyTo(apane);
        label(apane,
              "actor  frame " + std::to_string(ac.actorFrame) + (ac.actorHeld ? " (held)" : ""), 6,
              16, 0.5);
        label(apane, kf.components[lead] + ": " + ac.actorClass, 6, 34, 0.45,
              classColour(ac.actorClass));
      } else {
        label(apane, "actor: no keyframe yet", 6, 16, 0.5);
      }
      x += actorW;
    }
    // Avatar(s).
    deformer.deformInto(plan.frames[i].face, deformed);
    renderer.render(deformed, avatarImg);
    cv::Mat vpane = cm(cv::Rect(x, 0, avatarW, H));
    wrap(avatarImg).copyTo(vpane);
    label(vpane, "avatar (Persona)", 6, 16, 0.5);
    x += avatarW;
    if (o.compareUserMask) {
      deformer.deformInto(plan.frames[i].userFace, deformed);
      renderer.render(deformed, avatarImg);
      cv::Mat upane = cm(cv::Rect(x, 0, avatarW, H));
      wrap(avatarImg).copyTo(upane);
      label(upane, "avatar (user's own mask K_U)", 6, 16, 0.5);
    }
    // Timeline: per component, the class of each keyframe, gaps dark, untracked black.
    const int y0 = H + 6, left = 70, tw = W - left - 6;
    for (std::size_t k = 0; k < nc; ++k) {
      const int y = y0 + rowH * static_cast<int>(k);
      label(cm, kf.components[k], 4, y + rowH - 3, 0.38, {200, 200, 200});
      for (std::size_t j = 0; j < n; ++j) {
        const int xa =
            left + static_cast<int>(static_cast<long long>(j) * tw / static_cast<long long>(n));
        const int xb = std::max(xa + 1, left + static_cast<int>(static_cast<long long>(j + 1) * tw /
                                                                static_cast<long long>(n)));
        const DrivenFrame& g = kf.frames[j];
        cv::Scalar col(0, 0, 0);
        if (g.tracked)
          col = g.components[k].matched() ? classColour(g.components[k].matchedClass)
                                          : cv::Scalar(60, 60, 66);
        cv::rectangle(cm, cv::Rect(xa, y + 2, xb - xa, rowH - 3), col, cv::FILLED);
      }
    }
    const int cx = left + static_cast<int>(static_cast<long long>(i) * tw /
                                           static_cast<long long>(std::max<std::size_t>(n, 1)));
    cv::line(cm, {cx, y0}, {cx, y0 + rowH * static_cast<int>(nc)}, {255, 255, 255}, 2);

    if (writer) {
      writer->write(canvas);
    } else {
      char name[32];
      std::snprintf(name, sizeof name, "frame_%06d.png", index);
      writePng(out / name, canvas, 1);
    }
    ++summary.frames;
    progress.report(std::min(1.0, summary.frames / double(std::max(1, wantedTotal))),
                    "frame " + std::to_string(index));
  }
  if (writer) writer->finish();
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace persona::avatar
