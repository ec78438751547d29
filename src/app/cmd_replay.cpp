// replay, live and the modes that do not exist yet (read, record).
#include <cstdio>
#include <filesystem>
#include <spdlog/spdlog.h>

#include "analysis/face_tracker.h"
#include "app/command.h"
#include "app/pipeline.h"
#include "capture/v4l2_source.h"
#include "capture/video_file_source.h"

namespace mimic::app {
namespace {

struct RunOptions {
  bool headless = false;
  std::string out;
  std::string trace;
  std::string pace;  // "", "realtime", "fast"
  int64_t maxFrames = -1;
};

void addRunOptions(CLI::App* cmd, RunOptions& o) {
  cmd->add_flag("--headless", o.headless, "No window: write outputs only");
  cmd->add_option("--out", o.out, "Write the overlay video to this file (.mp4, .avi, .mkv)");
  cmd->add_option("--trace", o.trace,
                  "Write one JSON object per processed frame to this file (JSON Lines)");
  cmd->add_option("--max-frames", o.maxFrames, "Stop after this many frames")
      ->check(CLI::PositiveNumber);
}

void printSummary(const char* mode, const PipelineSummary& s, const RunOptions& o) {
  std::fprintf(stderr, "%s: %lld frames processed, %lld tracked, %lld dropped in %.1f s (%.1f fps)%s\n",
               mode, static_cast<long long>(s.framesProcessed),
               static_cast<long long>(s.framesTracked), static_cast<long long>(s.framesDropped),
               s.seconds, s.seconds > 0 ? s.framesProcessed / s.seconds : 0.0,
               s.interrupted ? " (stopped by user)" : "");
  if (!o.out.empty()) std::fprintf(stderr, "%s: wrote overlay video %s\n", mode, o.out.c_str());
  if (!o.trace.empty()) std::fprintf(stderr, "%s: wrote trace %s\n", mode, o.trace.c_str());
}

// Shared tail of replay and live: tracker, pipeline, summary, exit code.
void run(const char* mode, capture::FrameSource& source, const core::Config& config,
         const RunOptions& o, bool live, CommandContext& context) {
  auto tracker = analysis::FaceTracker::create(config.tracker);
  if (!tracker) return context.fail(tracker.error().message);
  PipelineOptions options;
  options.live = live;
  options.headless = o.headless;
  options.outPath = o.out;
  options.tracePath = o.trace;
  options.maxFrames = o.maxFrames;
  options.title = std::string("mimic ") + mode + " - " + source.describe();
  installInterruptHandlers();
  auto summary = runPipeline(source, **tracker, config, options);
  if (!summary) return context.fail(summary.error().message);
  printSummary(mode, *summary, o);
  if (summary->sourceError) context.fail(summary->sourceError->message);
}

void notImplemented(CLI::App& app, CommandContext& context, const char* name,
                    const char* description, const char* issue) {
  CLI::App* cmd = app.add_subcommand(name, std::string(description) + " (not implemented yet)");
  cmd->allow_extras();
  cmd->callback([&context, name, issue] {
    context.fail(std::string(name) + ": not implemented yet (" + issue + ")", 2);
  });
}

}  // namespace

void registerReplayCommands(CLI::App& app, CommandContext& context) {
  {
    auto video = std::make_shared<std::string>();
    auto o = std::make_shared<RunOptions>();
    CLI::App* cmd = app.add_subcommand(
        "replay", "Play a recorded video or image sequence through the tracking pipeline");
    cmd->add_option("video", *video,
                    "Video file, image-sequence pattern (frames/%04d.png) or folder of images")
        ->required();
    addRunOptions(cmd, *o);
    cmd->add_option("--pace", o->pace,
                    "realtime (recorded frame rate) or fast (as fast as possible); default: "
                    "config pipeline.pacing, auto = realtime in a window, fast headless")
        ->check(CLI::IsMember({"realtime", "fast"}));
    cmd->callback([&context, video, o] {
      const core::Config* config = context.config();
      if (!config) return;
      if (!o->headless && o->out.empty() && o->trace.empty() && std::getenv("DISPLAY") == nullptr &&
          std::getenv("WAYLAND_DISPLAY") == nullptr)
        return context.fail("no display to open a window on: use --headless --out file.mp4");
      std::string pace = o->pace.empty() ? config->pipeline.pacing : o->pace;
      if (pace == "auto") pace = o->headless ? "fast" : "realtime";
      auto source = capture::VideoFileSource::open(
          *video, pace == "fast" ? capture::Pacing::kFast : capture::Pacing::kRealtime);
      if (!source) return context.fail(source.error().message);
      run("replay", **source, *config, *o, /*live=*/false, context);
    });
  }
  {
    auto o = std::make_shared<RunOptions>();
    auto device = std::make_shared<std::string>();
    auto format = std::make_shared<std::string>();
    auto size = std::make_shared<std::vector<int>>();
    auto fps = std::make_shared<int>(0);
    CLI::App* cmd = app.add_subcommand("live", "Track a V4L2 webcam in real time");
    cmd->add_option("--device", *device, "Camera device (default: config camera.device)");
    cmd->add_option("--format", *format, "Pixel format: auto, mjpeg or yuyv")
        ->check(CLI::IsMember({"auto", "mjpeg", "yuyv"}));
    cmd->add_option("--size", *size, "Requested resolution, e.g. --size 640 480")->expected(2);
    cmd->add_option("--fps", *fps, "Requested frame rate")->check(CLI::Range(1, 240));
    addRunOptions(cmd, *o);
    cmd->callback([&context, o, device, format, size, fps] {
      const core::Config* loaded = context.config();
      if (!loaded) return;
      core::Config config = *loaded;
      if (!device->empty()) config.camera.device = *device;
      if (!format->empty()) config.camera.format = *format;
      if (size->size() == 2) {
        config.camera.width = (*size)[0];
        config.camera.height = (*size)[1];
      }
      if (*fps > 0) config.camera.fps = *fps;
      auto source = capture::V4l2Source::open(config.camera);
      if (!source) return context.fail(source.error().message);
      run("live", **source, config, *o, /*live=*/true, context);
    });
  }
  notImplemented(app, context, "read", "Expression-reading overlay", "issue #3");
  notImplemented(app, context, "record", "Record a live session to recordings/", "a later issue");
}

}  // namespace mimic::app
