#pragma once
// Bosphorus scan categories and the expression classes (FACS action units and emotions)
// that the method learns. The one table of classes; components and learning use it.
#include <string>
#include <string_view>
#include <vector>

namespace persona {

enum class Category {
  Neutral,
  Emotion,
  LowerAU,
  UpperAU,
  CombinedAU,
  Yaw,
  Pitch,
  CrossRotation,
  Occlusion
};

// The category's tag in file names: "N", "E", "LFAU", "UFAU", "CAU", "YR", "PR", "CR", "O".
std::string_view categoryTag(Category c);
// Throws InvalidArgument for an unknown tag.
Category categoryFromTag(std::string_view tag);
// Rotations and occlusions are excluded from training (docs/method.md, section 1).
bool isExcluded(Category c);
std::string_view exclusionReason(Category c);

// Which part of the face a class acts on.
enum class FaceRegion { None, Lower, Upper, Both };

struct ExpressionClass {
  std::string name;  // "N", "E_HAPPY", "LFAU_12L", "UFAU_43"
  Category category;
  std::string code;  // "N", "HAPPY", "12L", "43"
  FaceRegion region;
  std::string description;  // FACS name
};

// Every class of the N, E, LFAU and UFAU categories, in a fixed order.
const std::vector<ExpressionClass>& expressionClasses();
// nullptr when the name is not a class of the table.
const ExpressionClass* findClass(std::string_view name);
// "LFAU_12L" from category and code.
std::string className(Category c, std::string_view code);

}  // namespace persona
