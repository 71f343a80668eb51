#include "persona/learn/components.h"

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
bool actsOn(FaceRegion classRegion, FaceRegion componentRegion) {
  return classRegion == FaceRegion::Both || classRegion == componentRegion;
}
}  // namespace

const std::vector<Component>& components() {
  using namespace ibug;
  static const std::vector<Component> table = {
      {ComponentId::Mouth, "mouth", kUpperLipTop, range(kMouthRight, 67, kUpperLipTop),
       FaceRegion::Lower, 30, 11},
      {ComponentId::RightEye, "right_eye", kRightEyeInner, range(36, 41, kRightEyeInner),
       FaceRegion::Upper, 20, 5},
      {ComponentId::LeftEye, "left_eye", kLeftEyeInner, range(42, 47, kLeftEyeInner),
       FaceRegion::Upper, 20, 5},
      {ComponentId::RightBrow, "right_brow", kRightEyeInner,
       range(kRightBrowFirst, kRightBrowLast, -1), FaceRegion::Upper, 20, 5},
      {ComponentId::LeftBrow, "left_brow", kLeftEyeInner, range(kLeftBrowFirst, kLeftBrowLast, -1),
       FaceRegion::Upper, 20, 5},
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

std::vector<std::string> componentClasses(const Component& c) {
  std::vector<std::string> out{"N"};
  for (const auto& k : expressionClasses())
    if (k.category != Category::Neutral && actsOn(k.region, c.region)) out.push_back(k.name);
  return out;
}

std::string componentLabel(const Component& c, std::string_view className) {
  const ExpressionClass* k = findClass(className);
  if (!k) return {};
  if (k->category == Category::Neutral) return "N";
  return actsOn(k->region, c.region) ? k->name : std::string("N");
}

const std::vector<std::pair<std::string, std::string>>& acceptedConfusions() {
  static const std::vector<std::pair<std::string, std::string>> pairs = {
      {"LFAU_26", "LFAU_27"}, {"LFAU_23", "LFAU_34"}};
  return pairs;
}

bool acceptedConfusion(std::string_view truth, std::string_view predicted) {
  if (truth == predicted) return true;
  for (const auto& [a, b] : acceptedConfusions())
    if ((truth == a && predicted == b) || (truth == b && predicted == a)) return true;
  return false;
}

}  // namespace persona
