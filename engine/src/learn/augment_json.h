#pragma once
// How a training's augmentation is written where it is recorded (the model's provenance and
// the training report), so both name its settings alike.
#include <nlohmann/json.hpp>

#include "persona/learn/augment.h"

namespace persona::detail {

inline nlohmann::json augmentJson(const AugmentOptions& a) {
  return {{"copies", a.copies}, {"rotation", a.rotation}, {"scale", a.scale},
          {"shift", a.shift},   {"noise", a.noise},       {"lip_closure", a.lipClosure}};
}

}  // namespace persona::detail
