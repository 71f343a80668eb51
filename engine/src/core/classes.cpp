#include "persona/core/classes.h"

#include "persona/core/error.h"

namespace persona {

namespace {
struct CategoryInfo {
  Category category;
  std::string_view tag;
  std::string_view exclusion;  // empty: used for training
};
constexpr CategoryInfo kCategories[] = {
    {Category::Neutral, "N", ""},
    {Category::Emotion, "E", ""},
    {Category::LowerAU, "LFAU", ""},
    {Category::UpperAU, "UFAU", ""},
    {Category::CombinedAU, "CAU", ""},
    {Category::Yaw, "YR", "head rotation (yaw)"},
    {Category::Pitch, "PR", "head rotation (pitch)"},
    {Category::CrossRotation, "CR", "head rotation (cross)"},
    {Category::Occlusion, "O", "occlusion"},
};
const CategoryInfo& infoOf(Category c) {
  for (const auto& i : kCategories)
    if (i.category == c) return i;
  throw InvalidArgument("unknown category");
}
}  // namespace

std::string_view categoryTag(Category c) { return infoOf(c).tag; }

Category categoryFromTag(std::string_view tag) {
  for (const auto& i : kCategories)
    if (i.tag == tag) return i.category;
  throw InvalidArgument("unknown Bosphorus category '" + std::string(tag) + "'");
}

bool isExcluded(Category c) { return !infoOf(c).exclusion.empty(); }
std::string_view exclusionReason(Category c) { return infoOf(c).exclusion; }

std::string className(Category c, std::string_view code) {
  if (c == Category::Neutral) return "N";
  return std::string(categoryTag(c)) + "_" + std::string(code);
}

const std::vector<ExpressionClass>& expressionClasses() {
  static const std::vector<ExpressionClass> table = [] {
    std::vector<ExpressionClass> t;
    auto add = [&t](Category c, std::string code, FaceRegion r, std::string description) {
      t.push_back({className(c, code), c, std::move(code), r, std::move(description)});
    };
    using C = Category;
    using R = FaceRegion;
    add(C::Neutral, "N", R::None, "neutral face");
    add(C::Emotion, "ANGER", R::Both, "anger (AU 4+5+7+17+23+24)");
    add(C::Emotion, "DISGUST", R::Both, "disgust (AU 4+6+9+10+15+16)");
    add(C::Emotion, "FEAR", R::Both, "fear (AU 1+2+4+5+7+20+25+26)");
    add(C::Emotion, "HAPPY", R::Both, "happiness (AU 6+12+25)");
    add(C::Emotion, "SADNESS", R::Both, "sadness (AU 1+4+15)");
    add(C::Emotion, "SURPRISE", R::Both, "surprise (AU 1+2+5+25+26)");
    add(C::LowerAU, "9", R::Lower, "nose wrinkler");
    add(C::LowerAU, "10", R::Lower, "upper lip raiser");
    add(C::LowerAU, "12", R::Lower, "lip corner puller");
    add(C::LowerAU, "12L", R::Lower, "lip corner puller, left");
    add(C::LowerAU, "12R", R::Lower, "lip corner puller, right");
    add(C::LowerAU, "12LW", R::Lower, "lip corner puller, left, weak");
    add(C::LowerAU, "14", R::Lower, "dimpler");
    add(C::LowerAU, "15", R::Lower, "lip corner depressor");
    add(C::LowerAU, "16", R::Lower, "lower lip depressor");
    add(C::LowerAU, "17", R::Lower, "chin raiser");
    add(C::LowerAU, "18", R::Lower, "lip pucker");
    add(C::LowerAU, "20", R::Lower, "lip stretcher");
    add(C::LowerAU, "22", R::Lower, "lip funneler");
    add(C::LowerAU, "23", R::Lower, "lip tightener");
    add(C::LowerAU, "24", R::Lower, "lip presser");
    add(C::LowerAU, "25", R::Lower, "lips part");
    add(C::LowerAU, "26", R::Lower, "jaw drop");
    add(C::LowerAU, "27", R::Lower, "mouth stretch");
    add(C::LowerAU, "28", R::Lower, "lip suck");
    add(C::LowerAU, "34", R::Lower, "cheek puff");
    add(C::UpperAU, "1", R::Upper, "inner brow raiser");
    add(C::UpperAU, "2", R::Upper, "outer brow raiser");
    add(C::UpperAU, "4", R::Upper, "brow lowerer");
    add(C::UpperAU, "43", R::Upper, "eyes closed");
    add(C::UpperAU, "44", R::Upper, "squint");
    return t;
  }();
  return table;
}

const ExpressionClass* findClass(std::string_view name) {
  for (const auto& c : expressionClasses())
    if (c.name == name) return &c;
  return nullptr;
}

}  // namespace persona
