// What the pipeline modes share (replay, live, read in cmd_replay.cpp; record in
// cmd_record.cpp): the run options, the camera options, and the run itself (tracker, person
// model, pipeline, summary, exit code). Defined in cmd_replay.cpp.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/command.h"
#include "app/outputs/output_options.h"
#include "app/recorded_analysis.h"
#include "avatar/drive/avatar_spec.h"
#include "capture/frame.h"
#include "capture/frame_source.h"
#include "core/config.h"
#include "core/error.h"

namespace mimic::app {

struct RunOptions {
  bool headless = false;
  std::string out;
  std::string trace;
  std::string pace;  // "", "realtime", "fast"
  int64_t maxFrames = -1;
  std::string person;
  avatar::AvatarSpec avatar;  // --avatar, --avatar-landmarks, --dynamics, --seed, --drive
  OutputOptions outputs;      // --vmc, --export-csv
  std::vector<int> viewSize{1280, 720};
  std::string tracker;  // "", "aam", "dlib"
  int loop = 1;               // replay: play the recording this many times (soak runs)
  double reportEveryS = 0;    // log a latency/frame-time/RSS window this often (0 = never)
  std::string analysis;       // replay of a session: "" or "rerun" (track again), "recorded"
  std::shared_ptr<const RecordedAnalysis> recorded;  // loaded for --analysis recorded
  // record: every captured frame (PipelineOptions::onCaptured) and an append-only trace.
  std::function<core::Result<void>(const capture::Frame&)> onCaptured;
  bool traceAppend = false;
  // Called once the person model and the tracker are ready, just before the pipeline starts
  // (record creates its session folder there, so bad input leaves none); an error stops the run.
  std::function<core::Result<void>()> beforeStart;
};

void addRunOptions(CLI::App* cmd, RunOptions& o, bool personRequired = false);

void run(const char* mode, capture::FrameSource& source, const core::Config& config,
         const RunOptions& o, bool live, CommandContext& context, bool readLayout = false);

// Camera options over the config (camera.*).
struct CameraArgs {
  std::string device, format;
  std::vector<int> size;
  int fps = 0;
};

void addCameraOptions(CLI::App* cmd, CameraArgs& a);

// The effective config with the camera options applied; nullopt (error printed) when the
// config is invalid.
std::optional<core::Config> configWithCamera(const CameraArgs& a, CommandContext& context);

// The record subcommand (cmd_record.cpp), registered by registerReplayCommands.
void registerRecordCommand(CLI::App& app, CommandContext& context);

}  // namespace mimic::app
