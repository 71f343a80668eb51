#pragma once
// The small model the engine tests classify with: trained on 10 parametric landmark subjects
// (learn/synthetic.h, magnitude 1.5), one restart, 200 epochs, seed 3. fullMask: the scans
// carry whole control masks, so the model stores depth samples (build and drive need them).
#include <vector>

#include "persona/learn/synthetic.h"
#include "persona/learn/training.h"

namespace persona::test {

inline std::vector<ScanResult> parametricScans(bool fullMask) {
  SyntheticLandmarkOptions so;
  so.subjects = 10;
  so.magnitude = 1.5;
  so.fullMask = fullMask;
  return syntheticLandmarkResults(so);
}

inline Model parametricModel(const std::vector<ScanResult>& scans) {
  TrainOptions to;
  to.restarts = 1;
  to.maxEpochs = 200;
  to.seed = 3;
  return train(scans, to).model;
}

}  // namespace persona::test
