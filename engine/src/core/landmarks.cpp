#include "persona/core/landmarks.h"

#include <algorithm>
#include <cctype>

#include "persona/core/error.h"
#include "persona/core/landmark_correspondence.h"

namespace persona {
namespace ibug {

namespace {
struct GroupRange {
  Group group;
  int first, last;
  std::string_view name;
};
constexpr GroupRange kGroups[] = {
    {Group::Jaw, 0, 16, "jaw"},
    {Group::RightBrow, 17, 21, "right_brow"},
    {Group::LeftBrow, 22, 26, "left_brow"},
    {Group::NoseBridge, 27, 30, "nose_bridge"},
    {Group::LowerNose, 31, 35, "lower_nose"},
    {Group::RightEye, 36, 41, "right_eye"},
    {Group::LeftEye, 42, 47, "left_eye"},
    {Group::OuterLips, 48, 59, "outer_lips"},
    {Group::InnerLips, 60, 67, "inner_lips"},
};
constexpr int kMirror[kCount] = {
    16, 15, 14, 13, 12, 11, 10, 9,  8,  7,  6,  5,  4, 3, 2, 1, 0,  // jaw
    26, 25, 24, 23, 22, 21, 20, 19, 18, 17,                         // brows
    27, 28, 29, 30, 35, 34, 33, 32, 31,                             // nose
    45, 44, 43, 42, 47, 46, 39, 38, 37, 36, 41, 40,                 // eyes
    54, 53, 52, 51, 50, 49, 48, 59, 58, 57, 56, 55,                 // outer lips
    64, 63, 62, 61, 60, 67, 66, 65,                                 // inner lips
};
const GroupRange& rangeOf(int index) {
  if (index < 0 || index >= kCount)
    throw InvalidArgument("iBUG index out of range 0..67: " + std::to_string(index));
  for (const auto& g : kGroups)
    if (index >= g.first && index <= g.last) return g;
  throw InvalidArgument("iBUG index out of range: " + std::to_string(index));
}
}  // namespace

Group groupOf(int index) { return rangeOf(index).group; }

std::string_view groupName(Group g) {
  for (const auto& r : kGroups)
    if (r.group == g) return r.name;
  return "?";
}

std::string pointName(int index) {
  const auto& g = rangeOf(index);
  return std::string(g.name) + "_" + std::to_string(index - g.first);
}

int mirror(int index) {
  rangeOf(index);
  return kMirror[index];
}

std::string_view mpeg4Of(int index) {
  rangeOf(index);
  switch (index) {
    case 8:
      return "2.1";
    case 17:
      return "4.6";
    case 19:
      return "4.4";
    case 21:
      return "4.2";
    case 22:
      return "4.1";
    case 24:
      return "4.3";
    case 26:
      return "4.5";
    case 30:
      return "9.3";
    case 33:
      return "9.15";
    case 36:
      return "3.12";
    case 39:
      return "3.8";
    case 42:
      return "3.11";
    case 45:
      return "3.7";
    case 48:
      return "8.4";
    case 51:
      return "8.1";
    case 54:
      return "8.3";
    case 57:
      return "8.2";
    case 60:
      return "2.5";
    case 61:
      return "2.7";
    case 62:
      return "2.2";
    case 63:
      return "2.6";
    case 64:
      return "2.4";
    case 65:
      return "2.8";
    case 66:
      return "2.3";
    case 67:
      return "2.9";
    default:
      return "";
  }
}

double outerEyeDistance(const Points2& p) { return (p[kRightEyeOuter] - p[kLeftEyeOuter]).norm(); }

double innerLipGap(const Points2& p) {
  double sum = 0;
  for (const auto& [upper, lower] : kInnerLipPairs) sum += (p[upper] - p[lower]).norm();
  return sum / kInnerLipPairs.size();
}

const Points2& meanFace() {
  // iBUG 68 in order; x to the subject's left (image right), y up, mm.
  // clang-format off
  static const double kTable[kCount][2] = {
      {-70, 30},  {-69, 14},  {-67, -2},  {-64, -18}, {-59, -33}, {-51, -47}, {-40, -60},
      {-24, -71}, {0, -77},   {24, -71},  {40, -60},  {51, -47},  {59, -33},  {64, -18},
      {67, -2},   {69, 14},   {70, 30},                                                  // jaw
      {-58, 44},  {-47, 51},  {-35, 53},  {-23, 51.5}, {-11, 47},                        // r brow
      {11, 47},   {23, 51.5}, {35, 53},   {47, 51},   {58, 44},                          // l brow
      {0, 32},    {0, 22},    {0, 12},    {0, 2},                                        // bridge
      {-14, -8},  {-7, -10},  {0, -11},   {7, -10},   {14, -8},                          // nose
      {-46, 33.5}, {-38, 37.5}, {-25, 38}, {-16, 32.5}, {-25, 28.5}, {-38, 28.5},        // r eye
      {16, 32.5}, {25, 38},   {38, 37.5}, {46, 33.5}, {38, 28.5}, {25, 28.5},            // l eye
      {-25, -38}, {-16, -32}, {-6, -29},  {0, -30},   {6, -29},   {16, -32},  {25, -38},
      {16, -45},  {6, -48},   {0, -48.5}, {-6, -48},  {-16, -45},                        // lips
      {-22, -38}, {-8, -37.8}, {0, -37.8}, {8, -37.8}, {22, -38}, {8, -38.2}, {0, -38.2},
      {-8, -38.2},                                                                        // inner
  };
  // clang-format on
  static const Points2 face = [] {
    Points2 f;
    f.reserve(kCount);
    for (const auto& p : kTable) f.emplace_back(p[0], p[1]);
    return f;
  }();
  return face;
}

}  // namespace ibug

namespace bosphorus {
namespace {
constexpr std::string_view kLabels[kCount] = {
    "Outer left eyebrow",     "Middle left eyebrow",
    "Inner left eyebrow",     "Inner right eyebrow",
    "Middle right eyebrow",   "Outer right eyebrow",
    "Outer left eye corner",  "Inner left eye corner",
    "Inner right eye corner", "Outer right eye corner",
    "Nose saddle left",       "Nose saddle right",
    "Left nose peak",         "Nose tip",
    "Right nose peak",        "Left mouth corner",
    "Upper lip outer middle", "Right mouth corner",
    "Upper lip inner middle", "Lower lip inner middle",
    "Lower lip outer middle", "Chin middle",
};
bool equalsIgnoringCase(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) ==
                  std::tolower(static_cast<unsigned char>(y));
         });
}
}  // namespace

std::string_view label(int index) {
  if (index < 0 || index >= kCount)
    throw InvalidArgument("Bosphorus landmark index out of range: " + std::to_string(index));
  return kLabels[index];
}

int ibugCounterpart(int index) {
  // File order; "left" is the image left = the subject's right (iBUG's "right").
  static constexpr int kIbug[kCount] = {17, 19, 21, 22, 24, 26, 36, 39, 42, 45, -1,
                                        -1, 31, 30, 35, 48, 51, 54, 62, 66, 57, 8};
  label(index);  // range check
  return kIbug[index];
}

int indexOfLabel(std::string_view text) {
  auto isBlank = [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; };
  while (!text.empty() && isBlank(text.front())) text.remove_prefix(1);
  while (!text.empty() && isBlank(text.back())) text.remove_suffix(1);
  for (int i = 0; i < kCount; ++i)
    if (equalsIgnoringCase(text, kLabels[i])) return i;
  return -1;
}
}  // namespace bosphorus

}  // namespace persona
