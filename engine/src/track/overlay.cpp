#include "persona/track/overlay.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <set>

#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/track/follow.h"
#include "persona/track/video_writer.h"

namespace persona {

namespace {
const cv::Scalar kColours[] = {{60, 230, 60},  {255, 90, 60},  {60, 160, 255},
                               {240, 220, 40}, {230, 60, 230}, {40, 230, 230}};

void polyline(cv::Mat& m, const Points2& p, int first, int last, bool closed, const cv::Scalar& c) {
  std::vector<cv::Point> pts;
  for (int i = first; i <= last; ++i)
    pts.emplace_back(static_cast<int>(std::lround(p[i].x() * 4)),
                     static_cast<int>(std::lround(p[i].y() * 4)));
  cv::polylines(m, pts, closed, c, 1, cv::LINE_AA, 2);
}
}  // namespace

void drawTrackFrame(RgbImage& image, const Track& track, int index) {
  drawTrackFrame(image, track, index, {});
}

void drawTrackFrame(RgbImage& image, const Track& track, int index,
                    const OverlayCaptions& captions) {
  if (image.empty()) return;
  cv::Mat m(image.height, image.width, CV_8UC3, image.rgb.data());
  for (std::size_t k = 0; k < track.faces.size(); ++k) {
    const FaceTrack& face = track.faces[k];
    const TrackFrame* f = face.find(index);
    if (!f || !f->success) continue;
    const cv::Scalar c = kColours[k % std::size(kColours)];
    const Points2& p = f->points;
    polyline(m, p, 0, 16, false, c);
    polyline(m, p, 17, 21, false, c);
    polyline(m, p, 22, 26, false, c);
    polyline(m, p, 27, 30, false, c);
    polyline(m, p, 31, 35, false, c);
    polyline(m, p, 36, 41, true, c);
    polyline(m, p, 42, 47, true, c);
    polyline(m, p, 48, 59, true, c);
    polyline(m, p, 60, 67, true, c);
    for (const auto& q : p)
      cv::circle(m,
                 cv::Point(static_cast<int>(std::lround(q.x() * 4)),
                           static_cast<int>(std::lround(q.y() * 4))),
                 6, c, cv::FILLED, cv::LINE_AA, 2);
    const Box b = f->box ? *f->box : Box::around(p);
    const cv::Rect r(static_cast<int>(b.x), static_cast<int>(b.y), static_cast<int>(b.width),
                     static_cast<int>(b.height));
    if (f->source == FrameSource::Followed) {
      // Dashed: the crop the landmarks were found in.
      for (int x = r.x; x < r.x + r.width; x += 8) {
        cv::line(m, {x, r.y}, {std::min(x + 4, r.x + r.width), r.y}, c, 1);
        cv::line(m, {x, r.y + r.height}, {std::min(x + 4, r.x + r.width), r.y + r.height}, c, 1);
      }
      for (int y = r.y; y < r.y + r.height; y += 8) {
        cv::line(m, {r.x, y}, {r.x, std::min(y + 4, r.y + r.height)}, c, 1);
        cv::line(m, {r.x + r.width, y}, {r.x + r.width, std::min(y + 4, r.y + r.height)}, c, 1);
      }
    } else {
      cv::rectangle(m, r, c, 1);
    }
    char text[96];
    std::snprintf(text, sizeof text, "%s %.2f %s", face.label.c_str(), f->confidence,
                  std::string(toString(f->source)).c_str());
    cv::putText(m, text, {r.x, std::max(12, r.y - 5)}, cv::FONT_HERSHEY_SIMPLEX, 0.45, c, 1,
                cv::LINE_AA);
    const auto cap = captions.find({face.id, index});
    if (cap != captions.end())
      for (std::size_t l = 0; l < cap->second.size(); ++l)
        cv::putText(m, cap->second[l], {r.x, r.y + r.height + 16 + 16 * static_cast<int>(l)},
                    cv::FONT_HERSHEY_SIMPLEX, 0.45, c, 1, cv::LINE_AA);
  }
  char text[32];
  std::snprintf(text, sizeof text, "frame %d", index);
  cv::putText(m, text, {8, image.height - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {255, 255, 255}, 1,
              cv::LINE_AA);
}

bool isVideoPath(const std::filesystem::path& out) {
  std::string ext = out.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  return ext == ".avi" || ext == ".mp4" || ext == ".mov" || ext == ".mkv";
}

int writeOverlay(const Track& track, const std::filesystem::path& videoIn,
                 const std::filesystem::path& out, const OverlayOptions& options,
                 const Progress& progress) {
  const std::filesystem::path video =
      videoIn.empty() ? std::filesystem::path(track.video.path) : videoIn;
  if (video.empty())
    throw InvalidArgument("the track names no source video: give the video to draw on", {}, -1,
                          "video");
  auto reader = openVideo(video);
  const VideoInfo info = reader->info();
  const std::set<int> wanted(options.frames.begin(), options.frames.end());
  const int last =
      wanted.empty() ? (info.frameCount > 0 ? info.frameCount - 1 : 1 << 30) : *wanted.rbegin();
  const bool asVideo = isVideoPath(out);
  std::unique_ptr<VideoFileWriter> writer;
  if (asVideo)
    writer = std::make_unique<VideoFileWriter>(out, info.fps, info.width, info.height);
  else
    ensureDirectory(out);
  RgbImage frame;
  int written = 0;
  for (int index = 0; index <= last && reader->read(frame); ++index) {
    if (progress.cancelled()) {
      if (writer) writer->finish();  // the frames written so far are kept
      throw Cancelled();
    }
    if (!wanted.empty() && !wanted.count(index)) continue;
    drawTrackFrame(frame, track, index, options.captions);
    if (asVideo) {
      writer->write(frame);
    } else {
      char name[32];
      std::snprintf(name, sizeof name, "frame_%06d.png", index);
      writePng(out / name, frame, 1);
    }
    ++written;
    progress.report(std::min(1.0, (index + 1.0) / (last + 1.0)), "frame " + std::to_string(index));
  }
  if (writer) writer->finish();
  return written;
}

}  // namespace persona
