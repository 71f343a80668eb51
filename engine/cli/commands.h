#pragma once
// The list of subcommands. Each lives in its own cmd_*.cpp and registers itself here.
#include <vector>

#include "common.h"

namespace persona::cli {

void registerScanInfo(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands);
void registerExportCloud(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands);
void registerSynth(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands);
void registerMaskStandard(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands);
void registerPrep(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands);
void registerBench(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands);
void registerTrack(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands);
void registerImport(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands);
void registerTrackInfo(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands);
void registerOverlay(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands);
void registerBenchTrack(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands);
void registerTrain(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands);
void registerClassify(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands);
void registerBenchTrain(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands);
void registerSynthPerformance(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands);
void registerPersona(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands);
void registerBenchPersona(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands);
void registerLandmarks(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands);
void registerDemo(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands);
void registerExport(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands);
void registerRealVideo(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands);
void registerCurate(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands);
void registerCorrectTrack(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands);
void registerCalibrate(CLI::App& app, std::vector<std::unique_ptr<Command>>& commands);

inline std::vector<Registrar> allCommands() {
  return {
      &registerScanInfo,     &registerExportCloud,  &registerSynth,
      &registerMaskStandard, &registerPrep,         &registerBench,
      &registerTrack,        &registerImport,       &registerTrackInfo,
      &registerOverlay,      &registerBenchTrack,   &registerTrain,
      &registerClassify,     &registerBenchTrain,   &registerSynthPerformance,
      &registerPersona,      &registerBenchPersona, &registerLandmarks,
      &registerDemo,         &registerExport,       &registerRealVideo,
      &registerCurate,       &registerCorrectTrack, &registerCalibrate,
  };
}

}  // namespace persona::cli
