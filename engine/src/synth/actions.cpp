#include "actions.h"

#include <algorithm>
#include <vector>

#include "persona/core/error.h"

namespace persona::synth {

namespace {
using enum Sides;

const std::map<std::string, Recipe>& recipes() {
  using A = AU;
  static const std::map<std::string, Recipe> table = {
      {"N", {}},
      {"E_ANGER",
       {{A::AU4, 1.0},
        {A::AU5, 0.6},
        {A::AU7, 0.8},
        {A::AU23, 0.8},
        {A::AU24, 0.3},
        {A::AU17, 0.3}}},
      {"E_DISGUST",
       {{A::AU9, 1.0},
        {A::AU10, 0.6},
        {A::AU4, 0.4},
        {A::AU6, 0.5},
        {A::AU15, 0.4},
        {A::AU16, 0.3}}},
      {"E_FEAR",
       {{A::AU1, 0.9},
        {A::AU2, 0.6},
        {A::AU4, 0.5},
        {A::AU5, 1.0},
        {A::AU7, 0.5},
        {A::AU20, 0.9},
        {A::AU25, 0.6},
        {A::AU26, 0.3}}},
      {"E_HAPPY", {{A::AU6, 0.9}, {A::AU12, 1.0}, {A::AU25, 0.5}}},
      {"E_SADNESS", {{A::AU1, 0.9}, {A::AU4, 0.6}, {A::AU15, 0.8}, {A::AU17, 0.4}}},
      {"E_SURPRISE", {{A::AU1, 1.0}, {A::AU2, 1.0}, {A::AU5, 0.8}, {A::AU26, 0.9}, {A::AU25, 0.3}}},
      {"LFAU_9", {{A::AU9, 1.0}}},
      {"LFAU_10", {{A::AU10, 1.0}}},
      {"LFAU_12", {{A::AU12, 1.0}}},
      {"LFAU_12L", {{A::AU12, 1.0, Left}}},
      {"LFAU_12R", {{A::AU12, 1.0, Right}}},
      {"LFAU_12LW", {{A::AU12, 0.45, Left}}},
      {"LFAU_14", {{A::AU14, 1.0}}},
      {"LFAU_15", {{A::AU15, 1.0}}},
      {"LFAU_16", {{A::AU16, 1.0}, {A::AU25, 0.4}}},
      {"LFAU_17", {{A::AU17, 1.0}}},
      {"LFAU_18", {{A::AU18, 1.0}}},
      {"LFAU_20", {{A::AU20, 1.0}}},
      {"LFAU_22", {{A::AU22, 1.0}, {A::AU25, 0.3}}},
      {"LFAU_23", {{A::AU23, 1.0}}},
      {"LFAU_24", {{A::AU24, 1.0}}},
      {"LFAU_25", {{A::AU25, 1.0}}},
      {"LFAU_26", {{A::AU26, 1.0}, {A::AU25, 0.5}}},
      {"LFAU_27", {{A::AU27, 1.0}, {A::AU25, 0.5}}},
      {"LFAU_28", {{A::AU28, 1.0}}},
      {"LFAU_34", {{A::AU34, 1.0}}},
      {"UFAU_1", {{A::AU1, 1.0}}},
      {"UFAU_2", {{A::AU2, 1.0}}},
      {"UFAU_4", {{A::AU4, 1.0}}},
      {"UFAU_43", {{A::AU43, 1.0}}},
      {"UFAU_44", {{A::AU44, 1.0}}},
      {"CAU_A22A25", {{A::AU22, 1.0}, {A::AU25, 1.0}}},
      {"CAU_A26A12lw", {{A::AU26, 1.0}, {A::AU12, 0.45, Left}}},
      // Rotations and occlusions are performed on a neutral face.
      {"YR_R10", {}},
      {"O_EYE", {}},
  };
  return table;
}
}  // namespace

const Recipe* recipeOf(const std::string& className) {
  const auto& table = recipes();
  const auto it = table.find(className);
  return it == table.end() ? nullptr : &it->second;
}

Activation sampleActivation(const ScanId& id, const Identity& identity, Rng& rng) {
  const Recipe* recipe = recipeOf(id.className());
  if (!recipe)
    throw InvalidArgument("the generator has no recipe for class '" + id.className() + "'");
  return sampleActivation(*recipe, identity, rng);
}

Activation sampleActivation(const Recipe& recipe, const Identity& identity, Rng& rng,
                            bool leakage) {
  Activation act{};
  const double asym = identity.asymmetry + normal(rng, 0.0, 0.05);
  for (const Step& step : recipe) {
    const int a = static_cast<int>(step.au);
    const double base =
        step.intensity * identity.strength[a] * std::clamp(normal(rng, 1.0, 0.12), 0.6, 1.4);
    const double left = base * (1.0 + asym), right = base * (1.0 - asym);
    if (step.sides != Right) act[a][1] += left;
    if (step.sides != Left) act[a][0] += right;
  }
  if (!leakage) return act;
  // Leakage: people never perform one AU alone.
  const double leak = recipe.empty() ? 0.06 : 0.12;
  for (int k = 0; k < 2; ++k) {
    const int a = static_cast<int>(uniform01(rng) * kAUCount) % kAUCount;
    const double v = uniform(rng, 0.0, leak);
    act[a][0] += v;
    act[a][1] += v * uniform(rng, 0.7, 1.3);
  }
  return act;
}

std::map<std::string, double> describe(const Activation& act) {
  std::map<std::string, double> out;
  for (int a = 0; a < kAUCount; ++a)
    for (int side = 0; side < 2; ++side)
      if (act[a][side] != 0.0)
        out["AU" + std::to_string(facsNumber(static_cast<AU>(a))) + (side ? "L" : "R")] =
            act[a][side];
  return out;
}

}  // namespace persona::synth
