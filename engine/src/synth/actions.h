#pragma once
// Which action units each Bosphorus class performs, and how one scan's intensities are
// drawn (per-subject strength, per-scan variation, asymmetry, leakage of other AUs).
#include <map>
#include <string>

#include "face_rig.h"
#include "persona/scan/bosphorus.h"

namespace persona::synth {

// Throws InvalidArgument for a class the generator cannot perform.
Activation sampleActivation(const ScanId& id, const Identity& identity, Rng& rng);
// "AU12L" → intensity, for the ground-truth file (only non-zero entries).
std::map<std::string, double> describe(const Activation& act);

}  // namespace persona::synth
