#include "bench_model.h"

#include <string>

#include "persona/learn/synthetic.h"
#include "persona/learn/training.h"

namespace persona::cli {

BenchModel trainBenchModel(int subjects, std::uint64_t seed, Session& session) {
  SyntheticLandmarkOptions so;
  so.subjects = subjects;
  so.seed = seed;
  so.fullMask = true;
  BenchModel b;
  b.scans = syntheticLandmarkResults(so);
  TrainOptions to;
  to.seed = seed;
  to.restarts = 1;
  to.maxEpochs = 200;
  to.database = "parametric landmarks";
  b.model = train(b.scans, to, session.progress("training the bench model")).model;
  session.finishProgress();
  for (const auto& s : b.model.provenance.testSubjects)
    b.testSubjects.push_back(std::stoi(s.substr(2)));
  return b;
}

}  // namespace persona::cli
