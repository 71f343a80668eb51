#include "persona/track/follow.h"

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "core/opencv_image.h"
#include "persona/core/error.h"
#include "persona/core/files.h"
#include "persona/core/module.h"
#include "persona/geometry/procrustes.h"
#include "persona/track/border.h"
#include "track/video_module.h"

namespace persona {

// ------------------------------------------------------------------ video decoding
namespace {
class VideoReader : public FrameReader {
 public:
  explicit VideoReader(const std::filesystem::path& path) : path_(path) {
    requireRegularFile(path);  // a FIFO or device would block or never end
    static const auto open =
        detail::moduleFunction<PersonaVideoOpenDecoder>("video", "persona_video_open_decoder");
    decoder_.reset(open(path.c_str()));
    if (!decoder_) throw IoError("cannot open as a video (OpenCV videoio)", path);
    info_.path = path.string();
    info_.fps = decoder_->fps;
    info_.width = decoder_->width;
    info_.height = decoder_->height;
    info_.frameCount = decoder_->frameCount;
    if (info_.width <= 0 || info_.height <= 0) throw IoError("video has no frame size", path);
    if (!(info_.fps > 0 && info_.fps < 1000)) info_.fps = 25.0;
  }
  VideoInfo info() const override { return info_; }
  bool read(RgbImage& frame) override {
    bool not8bit = false;
    const bool ok = decoder_->read(frame, not8bit);
    if (not8bit) throw IoError("video frames are not 8-bit colour", path_);
    return ok;
  }

 private:
  std::filesystem::path path_;
  std::unique_ptr<detail::VideoDecoder> decoder_;
  VideoInfo info_;
};
}  // namespace

std::unique_ptr<FrameReader> openVideo(const std::filesystem::path& path) {
  return std::make_unique<VideoReader>(path);
}

void TrackOptions::check() const {
  PERSONA_CHECK_OPTION(every, every >= 1, "must be at least 1");
  PERSONA_CHECK_OPTION(box, choice != FaceChoice::NearestBox || (box.width > 0 && box.height > 0),
                       "needs a positive width and height");
  PERSONA_CHECK_OPTION(minScore, minScore >= 0 && minScore <= 1, "must be in [0, 1]");
  PERSONA_CHECK_OPTION(detectPad, detectPad >= 0 && detectPad <= 2, "must be 0..2");
  PERSONA_CHECK_OPTION(maxUndetected, maxUndetected >= 0 && maxUndetected < HUGE_VAL,
                       "must be 0 (no limit) or a number of seconds");
  PERSONA_CHECK_OPTION(maxScaleChange, maxScaleChange > 1, "must be above 1");
  PERSONA_CHECK_OPTION(maxShift, maxShift > 0, "must be positive");
  PERSONA_CHECK_OPTION(cropScale, cropScale >= 1, "must be at least 1");
  PERSONA_CHECK_OPTION(identityThreshold, identityThreshold >= 0 && identityThreshold < HUGE_VAL,
                       "must be 0 (the tracker's own) or a positive number");
  PERSONA_CHECK_OPTION(maxFrames, maxFrames >= 0, "must not be negative");
  PERSONA_CHECK_OPTION(at, at >= 0, "must not be negative");
  PERSONA_CHECK_OPTION(at, at == 0 || choice == FaceChoice::NearestBox,
                       "needs the face chosen by its box (NearestBox)");
  PERSONA_CHECK_OPTION(at, maxFrames == 0 || at < maxFrames, "must be below maxFrames");
  PERSONA_CHECK_OPTION(backwardBytes, backwardBytes > 0, "must be positive");
}

// ------------------------------------------------------------------ the loop
namespace {
using Clock = std::chrono::steady_clock;

struct Person {
  int id = 0;
  // Face descriptors seen so far (the first kKeep and a ring of the latest kKeep).
  static constexpr std::size_t kKeep = 24;
  std::vector<Eigen::VectorXf> descriptors;
  std::size_t seen = 0;
  std::vector<TrackFrame> frames;  // successful frames only, in order
  void addDescriptor(const std::vector<float>& d) {
    if (d.empty()) return;
    Eigen::VectorXf v =
        Eigen::Map<const Eigen::VectorXf>(d.data(), static_cast<Eigen::Index>(d.size()));
    if (descriptors.size() < 2 * kKeep)
      descriptors.push_back(std::move(v));
    else
      descriptors[kKeep + (seen % kKeep)] = std::move(v);
    ++seen;
  }
};

struct Target {
  int person = 0;
  Points2 points;
  Points2 reference;   // points at the last detection
  int detectedAt = 0;  // the frame of that detection
  double score = 0.0;
};

// Average linkage: the mean distance to the person's descriptors. (The distance to their
// mean descriptor would shrink for everybody as a person collects descriptors.)
double descriptorDistance(const Person& p, const Eigen::VectorXf& d) {
  if (p.descriptors.empty() || p.descriptors.front().size() != d.size()) return 1e9;
  double s = 0;
  for (const auto& q : p.descriptors) s += (q - d).norm();
  return s / static_cast<double>(p.descriptors.size());
}
double descriptorDistance(const Person& p, const std::vector<float>& d) {
  if (d.empty()) return 1e9;
  return descriptorDistance(
      p, Eigen::Map<const Eigen::VectorXf>(d.data(), static_cast<Eigen::Index>(d.size())));
}
double personDistance(const Person& a, const Person& b) {
  if (a.descriptors.empty() || b.descriptors.empty()) return 1e9;
  double s = 0;
  for (const auto& q : b.descriptors) s += descriptorDistance(a, q);
  return s / static_cast<double>(b.descriptors.size());
}

Box cropAround(const Points2& pts, double scale) {
  const Box b = Box::around(pts);
  const double side = std::max(b.width, b.height) * scale;
  const Point2 c = b.center();
  return {c.x() - side / 2, c.y() - side / 2, side, side};
}

class Loop {
 public:
  Loop(const FrameOpener& open, LandmarkTracker& tracker, const TrackOptions& o,
       const Progress& progress, TrackRunStats& stats)
      : open_(open),
        tracker_(tracker),
        o_(o),
        identityThreshold_(o.identityThreshold > 0 ? o.identityThreshold
                                                   : tracker.identityThreshold()),
        progress_(progress),
        stats_(stats) {}

  // Forward from frame 'at' to the end, then (at > 0) backward from 'at' - 1 to frame 0,
  // starting from the face as it was at 'at'.
  Track run() {
    auto reader = open_();
    const VideoInfo info = reader->info();
    const auto start = Clock::now();
    total_ = o_.maxFrames > 0
                 ? (info.frameCount > 0 ? std::min(o_.maxFrames, info.frameCount) : o_.maxFrames)
                 : info.frameCount;
    fps_ = info.fps > 0 ? info.fps : 25.0;
    maxUndetectedFrames_ = o_.maxUndetected > 0
                               ? static_cast<int>(std::lround(o_.maxUndetected * fps_))
                               : std::numeric_limits<int>::max();
    std::deque<RgbImage> before;  // the last block of frames before 'at'
    try {
      forward(*reader, info, before);
      reader.reset();
      backward(before);
      followBack();
    } catch (const PluginError& e) {
      stats_.error = e.what();
    } catch (const Cancelled&) {
      stats_.cancelled = true;
      stats_.error = "cancelled by the user";
    }
    stats_.seconds = seconds(start);
    Track t = finish(info);
    t.tracker = tracker_.name();
    t.meshScheme = tracker_.meshScheme();
    if (!stats_.error.empty()) {
      const std::string kept =
          stats_.frames == 0 ? "none" : std::to_string(first_) + "-" + std::to_string(last_);
      t.incomplete = stats_.error + " (frames " + kept + " kept)";
    }
    return t;
  }

 private:
  std::size_t blockFrames(const RgbImage& frame) const {
    const std::size_t bytes = std::max<std::size_t>(1, frame.rgb.size());
    return std::max<std::size_t>(1, o_.backwardBytes / bytes);
  }

  bool read(FrameReader& reader, RgbImage& frame) {
    progress_.throwIfCancelled();
    const auto t0 = Clock::now();
    const bool ok = reader.read(frame);
    stats_.decodeSeconds += seconds(t0);
    return ok;
  }

  void processed(int index) {
    if (stats_.frames == 0) first_ = last_ = index;
    first_ = std::min(first_, index);
    last_ = std::max(last_, index);
    ++stats_.frames;
    report(stats_.frames, "frame " + std::to_string(index + 1) + "/" + std::to_string(total_));
  }

  // Progress over the frames to do and, once the first face is found at frame F > 0, the F
  // frames before it to follow it back into (never going backwards).
  void report(int done, const std::string& what) {
    if (total_ <= 0) return;
    const int work = total_ + std::max(0, firstFound_);
    fraction_ = std::max(fraction_, std::min(1.0, static_cast<double>(done) / work));
    progress_.report(fraction_, what);
  }

  void forward(FrameReader& reader, const VideoInfo& info, std::deque<RgbImage>& before) {
    RgbImage frame;
    for (int index = 0;; ++index) {
      if (o_.maxFrames > 0 && index >= o_.maxFrames) break;
      const bool ok = read(reader, frame);
      if (!ok) {
        if (index <= o_.at)
          throw DataError("the video has no frame " + std::to_string(o_.at) + " (it has " +
                              std::to_string(index) + ")",
                          info.path);
        break;
      }
      if (index < o_.at) {
        before.push_back(frame);
        if (before.size() > blockFrames(frame)) before.pop_front();
        length_ = index + 1;
        continue;
      }
      step(index, frame);
      length_ = index + 1;
      if (index == o_.at) anchor_ = snapshot();
      if (o_.at == 0 && firstFound_ < 0) {
        // Until the first face is found the frames are kept, to follow it back into them.
        if (!targets_.empty()) {
          firstFound_ = index;
          firstState_ = snapshot();
        } else {
          unfound_.push_back(frame);
          if (unfound_.size() > blockFrames(frame)) unfound_.pop_front();
        }
      }
      processed(index);
    }
  }

  void backward(std::deque<RgbImage>& block) {
    if (o_.at == 0) return;
    targets_ = anchor_.targets;
    lastDetect_ = anchor_.lastDetect;
    thumb_ = anchor_.thumb;
    lastSeen_ = anchor_.lastSeen;
    int end = o_.at;  // frames [0, end) are still to do
    while (end > 0) {
      if (block.empty()) readBlockBefore(end, block);
      const int begin = end - static_cast<int>(block.size());
      for (int index = end - 1; index >= begin; --index) {
        progress_.throwIfCancelled();
        step(index, block.back());
        block.pop_back();
        processed(index);
      }
      end = begin;
    }
  }

  // The frames up to 'end' (exclusive), read again from the first; the last ones that fit
  // in TrackOptions::backwardBytes are kept in 'block'.
  void readBlockBefore(int end, std::deque<RgbImage>& block) {
    auto reader = open_();
    RgbImage frame;
    for (int index = 0; index < end; ++index) {
      if (!read(*reader, frame))
        throw DataError("the video ended at frame " + std::to_string(index) +
                            " when read again (it had " + std::to_string(length_) + ")",
                        reader->info().path);
      block.push_back(frame);
      if (block.size() > blockFrames(frame)) block.pop_front();
    }
  }

  // The frames before the first detection (at == 0): the detector found no face there, but
  // the faces it found first are often already in them (face-api's tiny detector misses a
  // neutral start of some faces for a second or more, the very frames a user's
  // "first second" neutral is made of). They are followed back from that first detection,
  // without detecting again (it failed on these frames), while their points stay plausible
  // and up to a scene cut.
  void followBack() {
    if (firstFound_ <= 0) return;
    targets_ = firstState_.targets;
    thumb_ = firstState_.thumb;
    int end = firstFound_;
    while (end > 0 && !targets_.empty()) {
      if (unfound_.empty()) readBlockBefore(end, unfound_);
      const int begin = end - static_cast<int>(unfound_.size());
      for (int index = end - 1; index >= begin && !targets_.empty(); --index) {
        progress_.throwIfCancelled();
        if (sceneCut(unfound_.back())) {
          ++stats_.sceneCuts;
          return;
        }
        auto followed = follow(index, unfound_.back(), targets_);
        unfound_.pop_back();
        report(stats_.frames + (firstFound_ - index),
               "following back: frame " + std::to_string(index + 1));
        std::vector<Target> kept;
        for (auto& f : followed) {
          if (!f) continue;
          if (unconfirmed(index, f->target)) continue;
          keep(std::move(*f), kept);
          ++stats_.followedBack;
        }
        targets_ = std::move(kept);
      }
      end = begin;
    }
  }

  static double seconds(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
  }

  bool sceneCut(const RgbImage& frame) {
    const cv::Mat full(frame.height, frame.width, CV_8UC3,
                       const_cast<std::uint8_t*>(frame.rgb.data()));
    cv::Mat small, grey;
    cv::resize(full, small, cv::Size(64, 48), 0, 0, cv::INTER_AREA);
    cv::cvtColor(small, grey, cv::COLOR_RGB2GRAY);
    bool cut = false;
    if (!thumb_.empty()) cut = cv::norm(grey, thumb_, cv::NORM_L1) / grey.total() > o_.sceneCut;
    thumb_ = grey;
    return cut;
  }

  // The part of a box's area inside the frame.
  static double insideFraction(const Box& b, const RgbImage& frame) {
    const double w = std::min(b.x + b.width, static_cast<double>(frame.width)) - std::max(b.x, 0.0);
    const double h =
        std::min(b.y + b.height, static_cast<double>(frame.height)) - std::max(b.y, 0.0);
    const double area = b.width * b.height;
    return w > 0 && h > 0 && area > 0 ? w * h / area : 0.0;
  }

  // Followed points are plausible when the face keeps its size, stays near and keeps its
  // shape; the returned value in (0, 1] goes into the confidence, 0 means rejected.
  double plausibility(const Target& t, const Points2& next) const {
    const Box a = Box::around(t.points), b = Box::around(next);
    const double sa = std::max(a.width, a.height), sb = std::max(b.width, b.height);
    if (!(sa > 1 && sb > 1)) return 0;
    const double ratio = sb / sa;
    if (ratio > o_.maxScaleChange || ratio < 1 / o_.maxScaleChange) return 0;
    if ((b.center() - a.center()).norm() > o_.maxShift * sa) return 0;
    double residual = 1;
    try {
      residual = procrustes(next, t.reference).normalizedResidual;
    } catch (const Error&) {
      return 0;
    }
    constexpr double kMaxResidual = 0.1;
    if (residual > kMaxResidual) return 0;
    return std::max(0.05, 1.0 - residual / kMaxResidual);
  }

  TrackFrame makeFrame(int index, const FaceLandmarks& lm, double confidence, FrameSource src,
                       const Box& box) const {
    TrackFrame f;
    f.index = index;
    f.time = index / fps_;
    f.success = true;
    f.points = lm.points;
    f.mesh = lm.mesh;
    f.pose = lm.pose;
    f.confidence = std::clamp(confidence, 0.0, 1.0);
    f.source = src;
    f.box = box;
    return f;
  }

  // Landmarks of the targets on crops around their current points (boxes: the crops).
  std::vector<FaceLandmarks> followCrops(int index, const RgbImage& frame,
                                         const std::vector<Target>& targets,
                                         std::vector<Box>& boxes) {
    boxes.clear();
    for (const auto& t : targets) boxes.push_back(cropAround(t.points, o_.cropScale));
    const auto t0 = Clock::now();
    auto pts = tracker_.landmarks(index, frame, boxes);
    ++stats_.landmarkCalls;
    if (o_.mirror) mirrorAverage(index, frame, boxes, pts);
    stats_.pluginSeconds += seconds(t0);
    return pts;
  }

  // TrackOptions::mirror: the same crops of the mirrored frame (x -> width - x), their points
  // mirrored back and matched point to mirror point, averaged into 'pts'. A crop for which
  // either call found no face keeps what the unmirrored one gave.
  void mirrorAverage(int index, const RgbImage& frame, const std::vector<Box>& boxes,
                     std::vector<FaceLandmarks>& pts) {
    mirrored_.width = frame.width;
    mirrored_.height = frame.height;
    mirrored_.rgb.resize(frame.rgb.size());  // the buffer of the previous frame, reused
    const cv::Mat in(frame.height, frame.width, CV_8UC3,
                     const_cast<std::uint8_t*>(frame.rgb.data()));
    cv::Mat out(mirrored_.height, mirrored_.width, CV_8UC3, mirrored_.rgb.data());
    cv::flip(in, out, 1);
    std::vector<Box> flipped = boxes;
    for (Box& b : flipped) b.x = frame.width - b.x - b.width;
    const auto other = tracker_.landmarks(index, mirrored_, flipped);
    ++stats_.landmarkCalls;
    const auto n = static_cast<std::size_t>(ibug::kCount);
    for (std::size_t k = 0; k < pts.size() && k < other.size(); ++k) {
      if (pts[k].points.size() != n || other[k].points.size() != n) continue;
      for (int i = 0; i < ibug::kCount; ++i) {
        const Point2& q = other[k].points[static_cast<std::size_t>(ibug::mirror(i))];
        Point2& p = pts[k].points[static_cast<std::size_t>(i)];
        p = 0.5 * (p + Point2(frame.width - q.x(), q.y()));
      }
    }
  }

  // A target followed onto a frame: its new points and the frame they make.
  struct Followed {
    Target target;
    TrackFrame frame;
  };
  // Each target followed onto this frame's crop, or none where its points there are not
  // plausible (the face is lost).
  std::vector<std::optional<Followed>> follow(int index, const RgbImage& frame,
                                              const std::vector<Target>& targets) {
    std::vector<std::optional<Followed>> out(targets.size());
    if (targets.empty()) return out;
    std::vector<Box> boxes;
    const auto pts = followCrops(index, frame, targets, boxes);
    for (std::size_t k = 0; k < targets.size(); ++k) {
      // A crop mostly outside the frame is a face leaving it: the landmark net would still
      // draw a face on the strip that is left.
      const double p = pts[k].points.size() == static_cast<std::size_t>(ibug::kCount) &&
                               insideFraction(boxes[k], frame) >= 0.5
                           ? plausibility(targets[k], pts[k].points)
                           : 0.0;
      if (p <= 0) {
        ++stats_.lost;
        continue;
      }
      Followed f{targets[k],
                 makeFrame(index, pts[k], targets[k].score * p, FrameSource::Followed, boxes[k])};
      f.target.points = pts[k].points;
      out[k] = std::move(f);
    }
    return out;
  }

  void step(int index, const RgbImage& frame) {
    const bool cut = sceneCut(frame);
    if (cut) ++stats_.sceneCuts;
    if (targets_.empty() || cut) {
      detect(index, frame, false);  // after a cut the faces are found anew
    } else if (std::abs(index - lastDetect_) >= o_.every) {
      detect(index, frame, true);
    } else {
      auto followed = follow(index, frame, targets_);
      if (std::all_of(followed.begin(), followed.end(),
                      [](const auto& f) { return f.has_value(); })) {
        std::vector<Target> kept;
        for (auto& f : followed) keep(std::move(*f), kept);
        targets_ = std::move(kept);
      } else {
        // A face lost: detect, and keep following the faces that were not.
        detect(index, frame, true, std::move(followed));
      }
    }
    seen();
  }

  // A face followed onto frame 'index' farther than maxUndetected from the detection that
  // last found it (either way in time): counted, and to be dropped.
  bool unconfirmed(int index, const Target& t) {
    if (std::abs(index - t.detectedAt) <= maxUndetectedFrames_) return false;
    ++stats_.unconfirmed;
    return true;
  }

  // A followed face kept: its target into 'targets', its frame into its person's.
  void keep(Followed&& f, std::vector<Target>& targets) {
    targets.push_back(std::move(f.target));
    persons_[targets.back().person].frames.push_back(std::move(f.frame));
  }

  // NearestBox: where the chosen face was last seen.
  void seen() {
    if (o_.choice == FaceChoice::NearestBox && !targets_.empty())
      lastSeen_ = Box::around(targets_[0].points);
  }

  // The detector's faces in the frame, inside a border of 'pad' (persona/track/border.h) when
  // it is not 0, in frame pixels; detections scored below minScore, and those whose landmarks
  // fill only a small part of their box (not a face the landmark net understood, e.g. a box
  // around a whole head seen from behind), left out.
  std::vector<DetectedFace> detectFaces(int index, const RgbImage& frame, bool identity,
                                        double pad) {
    const auto t0 = Clock::now();
    Point2 offset(0, 0);
    auto faces =
        pad > 0 ? tracker_.detect(index, withBorder(frame, pad, PadFill::Edge, offset), identity)
                : tracker_.detect(index, frame, identity);
    stats_.pluginSeconds += seconds(t0);
    ++stats_.detectCalls;
    std::erase_if(faces, [&](const DetectedFace& f) {
      if (f.score < o_.minScore || f.points.size() != static_cast<std::size_t>(ibug::kCount))
        return true;
      const Box lm = Box::around(f.points);
      return lm.width < o_.minFill * f.box.width || lm.height < o_.minFill * f.box.height;
    });
    for (DetectedFace& f : faces) {
      f.box.x -= offset.x();
      f.box.y -= offset.y();
      for (auto* pts : {&f.points, &f.mesh})
        for (Point2& p : *pts) p -= offset;
    }
    return faces;
  }

  // carry: the faces followed so far that the detection does not find again are kept where
  // they are followed plausibly onto this frame ('followed': already done for each of them;
  // empty: not yet). The detector (face-api's tiny one above all) misses faces that the
  // landmark net still holds on a crop around their last points; dropping them at every
  // missed re-detection lost most of the frames of some faces. Without carry (a scene cut,
  // or nothing followed) only the detected faces remain.
  void detect(int index, const RgbImage& frame, bool carry,
              std::vector<std::optional<Followed>> followed = {}) {
    const bool identity = o_.choice == FaceChoice::Identity;
    lastDetect_ = index;
    auto faces = detectFaces(index, frame, identity, 0.0);
    // Fewer faces than are followed (or none at all): the detector may have missed faces that
    // fill the frame; it finds them with context around them. The frame as it is comes first,
    // so that faces small in a wide frame are not made smaller still.
    if (o_.detectPad > 0 && faces.size() < std::max<std::size_t>(1, targets_.size())) {
      auto bordered = detectFaces(index, frame, identity, o_.detectPad);
      if (bordered.size() > faces.size()) {
        faces = std::move(bordered);
        ++stats_.borderDetections;
      }
    }
    std::vector<Target> previous = std::move(targets_);
    targets_.clear();
    choose(index, faces, previous);
    if (o_.refine) refine(index, frame);
    if (carry) keepMissed(index, frame, previous, followed);
  }

  // The detected faces that become targets (and their frames), by the face choice.
  void choose(int index, const std::vector<DetectedFace>& faces,
              const std::vector<Target>& previous) {
    auto add = [&](int person, const DetectedFace& f) {
      Target t;
      t.person = person;
      t.points = t.reference = f.points;
      t.detectedAt = index;
      t.score = f.score;
      targets_.push_back(t);
      persons_[person].frames.push_back(makeFrame(index, f, f.score, FrameSource::Detected, f.box));
    };
    if (faces.empty()) return;
    if (o_.choice == FaceChoice::Largest) {
      const auto it = std::max_element(
          faces.begin(), faces.end(),
          [](const auto& a, const auto& b) { return a.box.area() < b.box.area(); });
      add(single(), *it);
    } else if (o_.choice == FaceChoice::NearestBox) {
      // Continue the face followed so far (or pick it up again where it was last seen);
      // before it was first seen, the face nearest the box.
      const DetectedFace* pick = nullptr;
      if (lastSeen_) {
        const Box prev = previous.empty() ? *lastSeen_ : Box::around(previous[0].points);
        double best = 0.1;
        for (const auto& f : faces)
          if (double v = f.box.iou(prev); v > best) {
            best = v;
            pick = &f;
          }
        if (!pick) return;
      } else {
        double best = 1e300;
        for (const auto& f : faces)
          if (double d = (f.box.center() - o_.box.center()).norm(); d < best) {
            best = d;
            pick = &f;
          }
      }
      add(single(), *pick);
    } else {
      assignIdentities(faces, previous, add);
    }
  }

  // The previous targets whose person no detected face continues, and that no detected
  // face overlaps (the detector did find that face, under another person), followed on.
  void keepMissed(int index, const RgbImage& frame, const std::vector<Target>& previous,
                  std::vector<std::optional<Followed>>& followed) {
    std::vector<std::size_t> missed;
    for (std::size_t k = 0; k < previous.size(); ++k) {
      const Target& p = previous[k];
      const Box was = Box::around(p.points);
      const bool found = std::any_of(targets_.begin(), targets_.end(), [&](const Target& t) {
        return t.person == p.person || Box::around(t.points).iou(was) > 0.3;
      });
      if (!found) missed.push_back(k);
    }
    if (missed.empty()) return;
    if (followed.empty()) {
      std::vector<Target> ts;
      for (std::size_t k : missed) ts.push_back(previous[k]);
      auto f = follow(index, frame, ts);
      followed.assign(previous.size(), std::nullopt);
      for (std::size_t i = 0; i < missed.size(); ++i) followed[missed[i]] = std::move(f[i]);
    }
    for (std::size_t k : missed) {
      if (!followed[k] || unconfirmed(index, followed[k]->target)) continue;
      ++stats_.keptUndetected;
      keep(std::move(*followed[k]), targets_);
    }
  }

  // Detected points come from the detector's box; followed ones from a crop around the
  // previous points. One landmark pass on that crop right after a detection puts both on
  // the same footing, so that re-detections do not make the points jump.
  void refine(int index, const RgbImage& frame) {
    if (targets_.empty()) return;
    std::vector<Box> boxes;
    const auto pts = followCrops(index, frame, targets_, boxes);
    for (std::size_t k = 0; k < targets_.size(); ++k) {
      Target& t = targets_[k];
      if (pts[k].points.size() != static_cast<std::size_t>(ibug::kCount) ||
          plausibility(t, pts[k].points) <= 0)
        continue;
      t.points = t.reference = pts[k].points;
      TrackFrame& f = persons_[static_cast<std::size_t>(t.person)].frames.back();
      f.points = pts[k].points;
      f.mesh = pts[k].mesh;
      if (pts[k].pose) f.pose = pts[k].pose;
    }
  }

  int single() {
    if (persons_.empty()) persons_.push_back(Person{});
    return 0;
  }

  template <typename Add>
  void assignIdentities(const std::vector<DetectedFace>& faces, const std::vector<Target>& previous,
                        Add& add) {
    // Greedy one-to-one matching on descriptor distance; without descriptors, box overlap
    // with the faces followed so far.
    struct Pair {
      double cost;
      std::size_t face;
      int person;
    };
    std::vector<Pair> pairs;
    for (std::size_t f = 0; f < faces.size(); ++f) {
      if (!faces[f].descriptor.empty()) {
        for (std::size_t p = 0; p < persons_.size(); ++p) {
          const double d = descriptorDistance(persons_[p], faces[f].descriptor);
          if (d < identityThreshold_) pairs.push_back({d, f, static_cast<int>(p)});
        }
      } else {
        for (const auto& t : previous) {
          const double v = faces[f].box.iou(Box::around(t.points));
          if (v > 0.2) pairs.push_back({1.0 - v, f, t.person});
        }
      }
    }
    std::sort(pairs.begin(), pairs.end(),
              [](const Pair& a, const Pair& b) { return a.cost < b.cost; });
    std::vector<int> personOf(faces.size(), -1);
    std::vector<bool> taken(persons_.size(), false);
    for (const auto& pr : pairs) {
      if (personOf[pr.face] >= 0 || taken[static_cast<std::size_t>(pr.person)]) continue;
      personOf[pr.face] = pr.person;
      taken[static_cast<std::size_t>(pr.person)] = true;
    }
    for (std::size_t f = 0; f < faces.size(); ++f) {
      if (personOf[f] < 0) {
        Person p;
        p.id = static_cast<int>(persons_.size());
        persons_.push_back(std::move(p));
        personOf[f] = static_cast<int>(persons_.size()) - 1;
      }
      persons_[static_cast<std::size_t>(personOf[f])].addDescriptor(faces[f].descriptor);
      add(personOf[f], faces[f]);
    }
  }

  static bool disjoint(const Person& a, const Person& b) {
    std::size_t i = 0, j = 0;
    while (i < a.frames.size() && j < b.frames.size()) {
      if (a.frames[i].index == b.frames[j].index) return false;
      a.frames[i].index < b.frames[j].index ? ++i : ++j;
    }
    return true;
  }

  Track finish(const VideoInfo& info) {
    Track t;
    t.video = info;
    // Frames followed backward came in descending order.
    for (auto& p : persons_)
      std::stable_sort(p.frames.begin(), p.frames.end(),
                       [](const auto& x, const auto& y) { return x.index < y.index; });
    if (o_.choice == FaceChoice::Identity) {
      // Persons split by one unlucky descriptor are merged back when their means agree and
      // they never appear in the same frame.
      for (bool merged = true; merged;) {
        merged = false;
        for (std::size_t a = 0; a < persons_.size() && !merged; ++a)
          for (std::size_t b = a + 1; b < persons_.size() && !merged; ++b) {
            Person& pa = persons_[a];
            Person& pb = persons_[b];
            const double d = personDistance(pa, pb);
            if (d >= identityThreshold_ || !disjoint(pa, pb)) continue;
            for (const auto& q : pb.descriptors)
              pa.addDescriptor(std::vector<float>(q.data(), q.data() + q.size()));
            pa.frames.insert(pa.frames.end(), std::make_move_iterator(pb.frames.begin()),
                             std::make_move_iterator(pb.frames.end()));
            std::sort(pa.frames.begin(), pa.frames.end(),
                      [](const auto& x, const auto& y) { return x.index < y.index; });
            persons_.erase(persons_.begin() + static_cast<long>(b));
            merged = true;
          }
      }
    }
    std::size_t most = 0;
    for (const auto& p : persons_) most = std::max(most, p.frames.size());
    std::vector<const Person*> kept;
    for (const auto& p : persons_) {
      if (o_.choice == FaceChoice::Identity &&
          (static_cast<int>(p.frames.size()) < o_.minPersonFrames ||
           static_cast<double>(p.frames.size()) < o_.minPresence * static_cast<double>(most)))
        continue;
      if (!p.frames.empty() || o_.choice != FaceChoice::Identity) kept.push_back(&p);
    }
    if (kept.empty() && o_.choice != FaceChoice::Identity) {
      static const Person none;
      kept.push_back(&none);
    }
    std::sort(kept.begin(), kept.end(), [](const Person* a, const Person* b) {
      const int fa = a->frames.empty() ? 1 << 30 : a->frames.front().index;
      const int fb = b->frames.empty() ? 1 << 30 : b->frames.front().index;
      return fa < fb;
    });
    for (std::size_t k = 0; k < kept.size(); ++k) {
      FaceTrack face;
      face.id = static_cast<int>(k);
      face.label = o_.choice == FaceChoice::Identity ? "person " + std::to_string(k + 1) : "face";
      std::size_t next = 0;
      const auto& fr = kept[k]->frames;
      for (int i = 0; i < length_; ++i) {
        if (next < fr.size() && fr[next].index == i) {
          face.frames.push_back(fr[next++]);
        } else {
          TrackFrame f;
          f.index = i;
          f.time = i / fps_;
          f.source = FrameSource::Detected;  // the detector found nothing to follow
          face.frames.push_back(f);
        }
      }
      t.faces.push_back(std::move(face));
    }
    return t;
  }

  // The loop's state after a frame: the backward pass starts from the one after 'at', and
  // following back from the first one with a face.
  struct State {
    std::vector<Target> targets;
    int lastDetect = -1;
    cv::Mat thumb;
    std::optional<Box> lastSeen;
  };
  State snapshot() const { return State{targets_, lastDetect_, thumb_.clone(), lastSeen_}; }

  const FrameOpener& open_;
  LandmarkTracker& tracker_;
  const TrackOptions& o_;
  const double identityThreshold_;  // o_'s, or the tracker's own
  const Progress& progress_;
  TrackRunStats& stats_;
  double fps_ = 25.0;
  int maxUndetectedFrames_ = 0;  // TrackOptions::maxUndetected in frames
  int total_ = 0;                // frames to do (0: unknown)
  double fraction_ = 0.0;        // the progress reported so far
  int length_ = 0;               // frames in the track: up to the last one read forward
  int first_ = 0, last_ = 0;     // the range of frames done
  State anchor_;
  std::optional<Box> lastSeen_;
  cv::Mat thumb_;
  RgbImage mirrored_;  // TrackOptions::mirror: the mirrored frame
  int lastDetect_ = -1;
  // at == 0: the first frame with a face (-1: none yet), the loop's state there, and the last
  // frames before it.
  int firstFound_ = -1;
  State firstState_;
  std::deque<RgbImage> unfound_;
  std::vector<Target> targets_;
  std::vector<Person> persons_;
};
}  // namespace

Track trackFrames(const FrameOpener& open, LandmarkTracker& tracker, const TrackOptions& options,
                  const Progress& progress, TrackRunStats* stats) {
  options.check();
  TrackRunStats local;
  TrackRunStats& s = stats ? *stats : local;
  s = TrackRunStats{};
  Loop loop(open, tracker, options, progress, s);
  return loop.run();
}

Track trackFrames(FrameReader& frames, LandmarkTracker& tracker, const TrackOptions& options,
                  const Progress& progress, TrackRunStats* stats) {
  PERSONA_CHECK_OPTION(at, options.at == 0, "needs a video that can be read again (a FrameOpener)");
  // A reader that forwards to 'frames', opened once (the forward pass is the only one).
  class Borrowed : public FrameReader {
   public:
    explicit Borrowed(FrameReader& r) : r_(r) {}
    VideoInfo info() const override { return r_.info(); }
    bool read(RgbImage& f) override { return r_.read(f); }

   private:
    FrameReader& r_;
  };
  return trackFrames([&frames] { return std::make_unique<Borrowed>(frames); }, tracker, options,
                     progress, stats);
}

}  // namespace persona
