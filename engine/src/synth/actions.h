#pragma once
// Which action units each Bosphorus class performs, and how one scan's intensities are
// drawn (per-subject strength, per-scan variation, asymmetry, leakage of other AUs).
#include <map>
#include <string>
#include <vector>

#include "face_rig.h"
#include "persona/scan/bosphorus.h"

namespace persona::synth {

// One step of a class's recipe: an AU at a nominal intensity, on both sides or one.
enum class Sides { Both, Left, Right };  // Left, Right: the subject's
struct Step {
  AU au;
  double intensity;
  Sides sides = Sides::Both;
};
using Recipe = std::vector<Step>;

// The AUs a class performs (the generator's table); nullptr for a class it cannot perform.
const Recipe* recipeOf(const std::string& className);

// One performance of a recipe by a subject, drawn as for one scan: per step the subject's
// strength times a per-performance variation, the subject's asymmetry with a per-performance
// jitter, and (leakage) a little of two random AUs.
Activation sampleActivation(const Recipe& recipe, const Identity& identity, Rng& rng,
                            bool leakage = true);
// The scan's class; throws InvalidArgument for a class the generator cannot perform.
Activation sampleActivation(const ScanId& id, const Identity& identity, Rng& rng);
// "AU12L" → intensity, for the ground-truth file (only non-zero entries).
std::map<std::string, double> describe(const Activation& act);

}  // namespace persona::synth
