#pragma once
// Landmark schemes: iBUG 300-W 68 points (0-based indices, "right" = the subject's right,
// which is the image left) and the 22 hand landmarks of the Bosphorus database.
// Coordinates: Eigen vectors; a missing landmark is std::nullopt.
#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace persona {

using Point2 = Eigen::Vector2d;
using Point3 = Eigen::Vector3d;
using Points2 = std::vector<Point2, Eigen::aligned_allocator<Point2>>;
using Points3 = std::vector<Point3, Eigen::aligned_allocator<Point3>>;

// Image pixels have y down; the scan, mask and reference frames have y up. Every change
// between the two goes through this mirror of the y axis, (x, y) -> (x, -y), which is its
// own inverse; a transform fitted after it (scan_from_image, mask_from_image) is then a
// proper similarity, never a reflection (docs/architecture.md, "Frames").
inline Point2 flipImageY(const Point2& p) { return {p.x(), -p.y()}; }

namespace ibug {
inline constexpr int kCount = 68;
// Named indices (0-based).
inline constexpr int kJawFirst = 0, kJawLast = 16, kChin = 8;
inline constexpr int kRightBrowFirst = 17, kRightBrowLast = 21;  // 17 outer .. 21 inner
inline constexpr int kLeftBrowFirst = 22, kLeftBrowLast = 26;    // 22 inner .. 26 outer
inline constexpr int kNoseBridgeTop = 27, kNoseTip = 30;
inline constexpr int kRightNostril = 31, kNoseBase = 33, kLeftNostril = 35;
inline constexpr int kRightEyeOuter = 36, kRightEyeInner = 39;
inline constexpr int kLeftEyeInner = 42, kLeftEyeOuter = 45;
inline constexpr int kMouthRight = 48, kUpperLipTop = 51, kMouthLeft = 54, kLowerLipBottom = 57;
inline constexpr int kInnerMouthRight = 60, kUpperLipInner = 62, kInnerMouthLeft = 64,
                     kLowerLipInner = 66;

enum class Group {
  Jaw,
  RightBrow,
  LeftBrow,
  NoseBridge,
  LowerNose,
  RightEye,
  LeftEye,
  OuterLips,
  InnerLips
};
Group groupOf(int index);
std::string_view groupName(Group g);
// Short descriptive name, e.g. "right_eye_outer" or "jaw_3".
std::string pointName(int index);
// The index of the mirror-image point (subject's left <-> right).
int mirror(int index);
// MPEG-4 feature point ("8.4") of an index, or empty when it has none (docs/formats.md).
std::string_view mpeg4Of(int index);
// The mean neutral face of the synthetic generator's design (docs/synth.md, "The mean
// face"): the 68 points' x, y in mm, scan frame (x to the subject's left, y up),
// mirror-symmetric about x = 0. The one copy of that table: the generator's rig, the
// parametric landmark data and the test databases use it.
const Points2& meanFace();
// The distance between the outer eye corners 36 and 45: the unit that makes image-space
// tolerances and lip gaps independent of the face's size in the image.
double outerEyeDistance(const Points2& p);
// The inner-lip points facing each other across the mouth, (upper, lower).
inline constexpr std::array<std::pair<int, int>, 3> kInnerLipPairs = {
    std::pair{61, 67}, std::pair{62, 66}, std::pair{63, 65}};
// The mean of the three inner-lip gaps (kInnerLipPairs), in the points' own units.
double innerLipGap(const Points2& p);
}  // namespace ibug

namespace bosphorus {
inline constexpr int kCount = 22;
// Indices in file order (docs/formats.md). "left" is the image left.
enum Landmark : int {
  OuterLeftEyebrow,
  MiddleLeftEyebrow,
  InnerLeftEyebrow,
  InnerRightEyebrow,
  MiddleRightEyebrow,
  OuterRightEyebrow,
  OuterLeftEyeCorner,
  InnerLeftEyeCorner,
  InnerRightEyeCorner,
  OuterRightEyeCorner,
  NoseSaddleLeft,
  NoseSaddleRight,
  LeftNosePeak,
  NoseTip,
  RightNosePeak,
  LeftMouthCorner,
  UpperLipOuterMiddle,
  RightMouthCorner,
  UpperLipInnerMiddle,
  LowerLipInnerMiddle,
  LowerLipOuterMiddle,
  ChinMiddle
};
// The label as written in .lm2/.lm3 files.
std::string_view label(int index);
// Index of a label (case and surrounding blanks ignored), or -1.
int indexOfLabel(std::string_view label);
}  // namespace bosphorus

template <typename P, int N>
using LandmarkSet = std::array<std::optional<P>, N>;
using Bosphorus2 = LandmarkSet<Point2, bosphorus::kCount>;
using Bosphorus3 = LandmarkSet<Point3, bosphorus::kCount>;

}  // namespace persona
