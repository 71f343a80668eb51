#include "persona/learn/components.h"

#include <algorithm>

#include "persona/core/error.h"
#include "persona/core/landmarks.h"

namespace persona {

namespace {
std::vector<int> range(int first, int last, int except) {
  std::vector<int> v;
  for (int i = first; i <= last; ++i)
    if (i != except) v.push_back(i);
  return v;
}
bool actsOnRegion(FaceRegion classRegion, FaceRegion componentRegion) {
  return classRegion == FaceRegion::Both || classRegion == componentRegion;
}
bool actsOn(const ExpressionClass& k, const Component& c, ClassMapping m) {
  if (!actsOnRegion(k.region, c.region)) return false;
  if (m == ClassMapping::Region || c.actingUnits.empty()) return true;
  for (int au : actionUnitsOf(k))
    if (std::find(c.actingUnits.begin(), c.actingUnits.end(), au) != c.actingUnits.end())
      return true;
  return false;
}
}  // namespace

std::string_view toString(ClassMapping m) {
  return m == ClassMapping::Region ? "region" : "action";
}

ClassMapping classMappingFromString(std::string_view s) {
  if (s == "region") return ClassMapping::Region;
  if (s == "action") return ClassMapping::Action;
  throw InvalidArgument("unknown class mapping '" + std::string(s) +
                        "' (expected region or action)");
}

std::vector<int> actionUnitsOf(const ExpressionClass& k) {
  std::vector<int> out;
  auto digitsAt = [](const std::string& s, std::size_t& i) {
    int v = 0;
    while (i < s.size() && s[i] >= '0' && s[i] <= '9') v = 10 * v + (s[i++] - '0');
    return v;
  };
  if (k.category == Category::LowerAU || k.category == Category::UpperAU) {
    std::size_t i = 0;
    if (!k.code.empty() && k.code[0] >= '0' && k.code[0] <= '9') out.push_back(digitsAt(k.code, i));
  } else if (k.category == Category::Emotion) {
    const auto at = k.description.find("AU ");
    if (at != std::string::npos) {
      std::size_t i = at + 3;
      while (i < k.description.size() && k.description[i] >= '0' && k.description[i] <= '9') {
        out.push_back(digitsAt(k.description, i));
        if (i < k.description.size() && k.description[i] == '+') ++i;
      }
    }
  }
  return out;
}

const std::vector<int>& noseBasePoints() {
  static const std::vector<int> points = range(ibug::kRightNostril, ibug::kLeftNostril, -1);
  return points;
}

const std::vector<Component>& components() {
  using namespace ibug;
  // AUs that move the eye landmarks: lid raiser, cheek raiser, lid tightener, nose wrinkler
  // (narrows the eye), eyes closed, squint, blink, wink. The brows: inner and outer brow
  // raisers, brow lowerer, nose wrinkler (lowers the brow).
  static const std::vector<int> kEyeUnits = {5, 6, 7, 9, 43, 44, 45, 46};
  static const std::vector<int> kBrowUnits = {1, 2, 4, 9};
  static const std::vector<Component> table = {
      {ComponentId::Mouth,
       "mouth",
       kUpperLipTop,
       range(kMouthRight, 67, kUpperLipTop),
       FaceRegion::Lower,
       30,
       11,
       {},
       {}},
      {ComponentId::RightEye,
       "right_eye",
       kRightEyeInner,
       range(36, 41, kRightEyeInner),
       FaceRegion::Upper,
       20,
       5,
       kEyeUnits,
       {}},
      {ComponentId::LeftEye,
       "left_eye",
       kLeftEyeInner,
       range(42, 47, kLeftEyeInner),
       FaceRegion::Upper,
       20,
       5,
       kEyeUnits,
       {}},
      {ComponentId::RightBrow,
       "right_brow",
       kRightEyeInner,
       range(kRightBrowFirst, kRightBrowLast, -1),
       FaceRegion::Upper,
       20,
       5,
       kBrowUnits,
       {}},
      {ComponentId::LeftBrow,
       "left_brow",
       kLeftEyeInner,
       range(kLeftBrowFirst, kLeftBrowLast, -1),
       FaceRegion::Upper,
       20,
       5,
       kBrowUnits,
       {}},
  };
  return table;
}

const Component& component(ComponentId id) {
  for (const auto& c : components())
    if (c.id == id) return c;
  throw InvalidArgument("unknown component id");
}

const Component* findComponent(std::string_view name) {
  for (const auto& c : components())
    if (c.name == name) return &c;
  return nullptr;
}

std::vector<std::string> componentClasses(const Component& c, ClassMapping m) {
  std::vector<std::string> out{"N"};
  for (const auto& k : expressionClasses())
    if (k.category != Category::Neutral && actsOn(k, c, m)) out.push_back(k.name);
  return out;
}

std::string componentLabel(const Component& c, std::string_view className, ClassMapping m) {
  const ExpressionClass* k = findClass(className);
  if (!k) return {};
  if (k->category == Category::Neutral) return "N";
  return actsOn(*k, c, m) ? k->name : std::string("N");
}

const std::vector<std::pair<std::string, std::string>>& acceptedConfusions() {
  static const std::vector<std::pair<std::string, std::string>> pairs = {{"LFAU_26", "LFAU_27"},
                                                                         {"LFAU_23", "LFAU_34"}};
  return pairs;
}

bool acceptedConfusion(std::string_view truth, std::string_view predicted) {
  if (truth == predicted) return true;
  for (const auto& [a, b] : acceptedConfusions())
    if ((truth == a && predicted == b) || (truth == b && predicted == a)) return true;
  return false;
}

}  // namespace persona
