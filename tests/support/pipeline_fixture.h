#pragma once
// A small trained model with its report, and an actor's and a user's track, made through the
// CLI as a user would (`persona train --report`, `persona import`), for the tests of the
// studio's Pipeline and Training view: a work folder of parametric landmark results of 10
// subjects (seconds to train with one restart), the actor and the user two of the model's
// held-out subjects.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "persona/core/files.h"
#include "persona/learn/synthetic.h"
#include "persona/learn/training.h"
#include "persona/prep/work_folder.h"
#include "support/subject_track.h"
#include "support/test_support.h"

namespace persona::test {

struct PipelineFixture {
  TempDir tmp;
  std::vector<ScanResult> scans;
  std::filesystem::path work, db, model, report, actor, user;

  // The train command line, and the same options for the engine (the studio's train job is
  // compared with the command).
  static QStringList trainArguments(const std::filesystem::path& work,
                                    const std::filesystem::path& model,
                                    const std::filesystem::path& report) {
    return {"train",      "--work", q(work),        "--out", q(model), "--report", q(report),
            "--restarts", "1",      "--max-epochs", "200",   "--seed", "3",        "--quiet"};
  }
  static TrainOptions trainOptions() {
    TrainOptions o;
    o.restarts = 1;
    o.maxEpochs = 200;
    o.seed = 3;
    return o;
  }

  // Empty on success, else what failed.
  QString make() {
    SyntheticLandmarkOptions so;
    so.subjects = 10;
    so.magnitude = 1.5;
    so.fullMask = true;
    scans = syntheticLandmarkResults(so);
    work = tmp.path / "work";
    db = tmp.path / "db";  // the workspace's database folder (no scans: the pipeline needs none)
    std::filesystem::create_directories(db);
    const WorkFolder folder(work);
    for (const auto& s : scans) {
      ensureDirectory(folder.scanFile(s.id).parent_path());
      writeScanResult(folder.scanFile(s.id), s);
    }
    model = tmp.path / "model.json";
    report = tmp.path / "model.report";
    const auto r = runCli(trainArguments(work, model, report));
    if (r.exitCode != 0) return "persona train: " + r.err;
    const auto m = nlohmann::json::parse(readTextFile(model));
    const auto test = m["provenance"]["test_subjects"];
    if (test.size() < 2) return QStringLiteral("fewer than 2 held-out subjects");
    actor = importSubjectTrack(scans, std::stoi(test[0].get<std::string>().substr(2)), tmp.path,
                               "actor", 1);
    user = importSubjectTrack(scans, std::stoi(test[1].get<std::string>().substr(2)), tmp.path,
                              "user", 30);
    if (!std::filesystem::exists(actor) || !std::filesystem::exists(user))
      return QStringLiteral("persona import failed");
    return {};
  }
};

}  // namespace persona::test
