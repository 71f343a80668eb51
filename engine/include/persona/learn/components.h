#pragma once
// The five facial components the method learns separately (docs/method.md, "Features";
// thesis §4.1.5): the ONE table of components, their anchors, points and class lists.
//
// iBUG "right" is the subject's right, which is the image left (persona/core/landmarks.h).
// Anchors: the mouth is anchored on the upper-lip middle (51), as in the thesis; each eye
// and each brow on that side's inner eye corner (39 right, 42 left), so brow features
// measure the brow relative to the eye, which is what AU 1, 2 and 4 change.
#include <string>
#include <string_view>
#include <vector>

#include "persona/core/classes.h"

namespace persona {

enum class ComponentId { Mouth, RightEye, LeftEye, RightBrow, LeftBrow };

// Which classes a component learns.
//   Region (the thesis): every class acting on the component's face region (upper-face AUs
//     and emotions for eyes and brows, lower-face AUs and emotions for the mouth);
//   Action: only classes whose action units include one of the component's actingUnits
//     (e.g. AU 1, 2, 4 for the brows but not for the eyes); the others count as N.
enum class ClassMapping { Region, Action };
std::string_view toString(ClassMapping m);  // "region", "action"
// InvalidArgument naming the value for anything else.
ClassMapping classMappingFromString(std::string_view s);

struct Component {
  ComponentId id;
  std::string name;              // "mouth", "right_eye", "left_eye", "right_brow", "left_brow"
  int anchor;                    // iBUG index the component's points are translated to
  std::vector<int> points;       // iBUG indices whose anchored x, y displacements are the features
                                 // (the anchor itself is left out: its displacement is always 0)
  FaceRegion region;             // Lower (mouth) or Upper (eyes, brows)
  int hiddenUnits;               // thesis: 30 for the mouth, 20 for the others
  int thesisPcaDimensions;       // thesis: 11 for the mouth, 5 for the others (for reports)
  std::vector<int> actingUnits;  // FACS AUs that move these points (ClassMapping::Action);
                                 // empty: every AU of the region
  // iBUG indices outside the component's region whose anchored x, y displacements are
  // features too, after those of 'points'. Empty in the table: a model trained with them sets
  // them (ComponentModel::contextPoints; train --mouth-nose gives the mouth noseBasePoints()).
  // They are not the component's vertices: pruning, matching and evaluation measure the
  // region alone (componentVertices, persona/persona/build.h).
  std::vector<int> contextPoints;

  int featureCount() const { return 2 * static_cast<int>(points.size() + contextPoints.size()); }
};

// The nose base 31-35, the mouth's context points with train --mouth-nose: AU 9 raises them
// and AU 10 barely moves them, so the two can be told apart (docs/method.md departure 26).
const std::vector<int>& noseBasePoints();

// Mouth, right eye, left eye, right brow, left brow: in this fixed order.
const std::vector<Component>& components();
const Component& component(ComponentId id);
// nullptr when the name is not a component's.
const Component* findComponent(std::string_view name);

// The classes a component learns: "N" first, then every class of expressionClasses() that
// acts on the component (by 'mapping'; emotions act on both regions), in the table's order.
std::vector<std::string> componentClasses(const Component& c,
                                          ClassMapping mapping = ClassMapping::Region);

// What a scan of class 'className' counts as for the component: the class itself when it
// acts on the component (by 'mapping'), "N" when it does not; empty when 'className' is not in
// the class table (e.g. combined AUs "CAU_*"), so the scan is not used.
std::string componentLabel(const Component& c, std::string_view className,
                           ClassMapping mapping = ClassMapping::Region);

// The FACS action units of a class: the AU number of an AU class ("LFAU_12L" → 12), the
// AUs listed in an emotion's description ("anger (AU 4+5+7+23)"), none for N.
std::vector<int> actionUnitsOf(const ExpressionClass& c);

// Accepted confusions (thesis §5): pairs of mouth classes that a classifier may swap and
// still be counted right in the lenient accuracy. True for (a, a) as well.
bool acceptedConfusion(std::string_view truth, std::string_view predicted);
const std::vector<std::pair<std::string, std::string>>& acceptedConfusions();

}  // namespace persona
