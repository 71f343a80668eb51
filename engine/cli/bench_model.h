#pragma once
// The model the benches of Persona stages train when no --model is given: the MLP classifiers
// on parametric landmark data of `subjects` generator subjects, one restart, 200 epochs.
#include <cstdint>
#include <vector>

#include "common.h"
#include "persona/learn/model.h"
#include "persona/prep/scan_result.h"

namespace persona::cli {

struct BenchModel {
  std::vector<ScanResult> scans;  // the parametric landmark data it was trained on
  Model model;
  std::vector<int> testSubjects;  // held-out subject numbers, in the model's order
};

BenchModel trainBenchModel(int subjects, std::uint64_t seed, Session& session);

}  // namespace persona::cli
