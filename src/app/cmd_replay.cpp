// replay, live and read; what they share with record (cmd_record.cpp) is in run_modes.h.
#include <cstdio>
#include <filesystem>
#include <spdlog/spdlog.h>

#include "analysis/fitting/fit_tracker.h"
#include "analysis/person_model/expression_reader.h"
#include "analysis/person_model/person_model.h"
#include "app/command.h"
#include "app/outputs/vmc_sink.h"
#include "app/pipeline.h"
#include "app/run_modes.h"
#include "capture/looping_source.h"
#include "capture/session_source.h"
#include "capture/v4l2_source.h"
#include "capture/video_file_source.h"

namespace mimic::app {

void addRunOptions(CLI::App* cmd, RunOptions& o, bool personRequired) {
  cmd->add_flag("--headless", o.headless, "No window: write outputs only");
  cmd->add_option("--out", o.out, "Write the composed view to this video file (.mp4, .avi, .mkv)");
  cmd->add_option("--trace", o.trace,
                  "Write one JSON object per processed frame to this file (JSON Lines)");
  cmd->add_option("--max-frames", o.maxFrames, "Stop after this many frames")
      ->check(CLI::PositiveNumber);
  auto* person = cmd->add_option("--person", o.person,
                                 "Person model from `mimic calibrate`: read expressions on its "
                                 "manifold (disk widget, trace \"manifold\", drag to control)");
  if (personRequired) person->required();
  cmd->add_option("--avatar", o.avatar.path, "glTF/GLB avatar (default: the generated head)");
  cmd->add_option("--avatar-landmarks", o.avatar.landmarksPath,
                  "The avatar's 68 landmark vertices (JSON, mimic.avatar_landmarks; default: "
                  "<avatar>.landmarks.json beside it, else found automatically and cached). From "
                  "a file, ARKit avatars are solved on them too, else by name; none: no search");
  cmd->add_option("--dynamics", o.avatar.dynamicsPath,
                  "Motion-model parameters from `mimic train-dynamics` (default: the person model's, "
                  "else the shipped config/dynamics_default.json)");
  cmd->add_option("--view-size", o.viewSize, "Composed view size, e.g. --view-size 1280 720")
      ->expected(2)
      ->check(CLI::Range(64, 8192))
      ->capture_default_str();
  cmd->add_option("--seed", o.avatar.seed, "Seed of the motion noise (same seed, same motion)")
      ->capture_default_str();
  cmd->add_option("--tracker", o.tracker,
                  "aam: the person model's 2.5D AAM fitter (the default with --person), dlib: "
                  "dlib's landmarks on every frame (the default without)")
      ->check(CLI::IsMember({"aam", "dlib"}));
  // Parsed here, once, into the mode (nothing downstream reads the option's text).
  cmd->add_option_function<std::string>(
         "--drive", [&o](const std::string& name) { o.avatar.drive = avatar::parseDriveMode(name); },
                  "How the avatar imitates (needs --person): mimic (the default: the face's point "
                  "on the expression manifold through the avatar's control map and the motion "
                  "models) or retarget (the appearance through the map A, frame by frame); `d` "
                  "switches in the window. Without --person the avatar follows the landmarks")
      ->check(CLI::IsMember({"mimic", "retarget"}));
  cmd->add_option("--react", o.avatar.reactPath,
                  "React instead of copying (needs --person and the mimic drive): rules in a TOML "
                  "file (config/react/*.toml) from the face's reading (label or disk region, "
                  "intensity, how long it held) to a target expression (a label or a disk point), "
                  "with a delay and a hold; the motion models make the transition; the HUD and "
                  "the trace (\"reaction\") name the rule reacting")
      ->check(CLI::ExistingFile);
  cmd->add_option("--vmc", o.outputs.vmc,
                  "Send the avatar's pose over the VMC protocol (OSC over UDP) to HOST:PORT "
                  "(port default 39539: VSeeFace, Warudo, VMagicMirror, VNyan): the 52 ARKit "
                  "weights, VRM presets and the head, one bundle per displayed frame")
      ->check([](const std::string& text) -> std::string {
        // Checked here, so a typo fails at once, not after the tracker has loaded.
        auto address = parseVmcAddress(text);
        return address ? std::string() : address.error().message;
      });
  cmd->add_option("--export-csv", o.outputs.csvPath,
                  "Write the avatar's ARKit weights and head rotation as a Live Link Face CSV "
                  "(one row per displayed frame, written as it goes)");
  cmd->add_option("--report-every", o.reportEveryS,
                  "Every this many seconds, log the last window's latency and frame-time "
                  "percentiles and the resident memory (default: never; 60 with replay --loop)")
      ->check(CLI::PositiveNumber);
}

namespace {

void printSummary(const char* mode, const PipelineSummary& s, const RunOptions& o) {
  std::fprintf(stderr, "%s: %lld frames processed, %lld tracked, %lld dropped in %.1f s (%.1f fps)%s\n",
               mode, static_cast<long long>(s.framesProcessed),
               static_cast<long long>(s.framesTracked), static_cast<long long>(s.framesDropped),
               s.seconds, s.seconds > 0 ? s.framesProcessed / s.seconds : 0.0,
               s.interrupted ? " (stopped by user)" : "");
  // Where frames went: captured = analysed + not analysed (+ no recorded analysis); analysed =
  // shown + skipped (in a window fed in real time, at the display for a newer frame).
  if (s.skipStale || s.framesSkipped > 0 || s.framesNotAnalysed > 0)
    std::fprintf(stderr, "%s: %lld captured, %lld not analysed; %lld frames analysed: %lld shown, "
                 "%lld skipped%s\n", mode, static_cast<long long>(s.framesCaptured),
                 static_cast<long long>(s.framesNotAnalysed),
                 static_cast<long long>(s.framesAnalysed),
                 static_cast<long long>(s.framesProcessed), static_cast<long long>(s.framesSkipped),
                 s.skipStale ? " at the display (a newer frame was ready)" : "");
  if (!o.person.empty())
    std::fprintf(stderr, "%s: %lld frames read on the manifold\n", mode,
                 static_cast<long long>(s.framesRead));
  if (s.framesUnanalysed > 0)
    std::fprintf(stderr, "%s: %lld frames have no recorded analysis (the live run dropped them) "
                 "and were skipped\n", mode, static_cast<long long>(s.framesUnanalysed));
  if (!o.out.empty()) std::fprintf(stderr, "%s: wrote video %s\n", mode, o.out.c_str());
  if (!o.trace.empty()) std::fprintf(stderr, "%s: wrote trace %s\n", mode, o.trace.c_str());
  if (s.stats) {
    if (const std::string line = s.stats->summaryLine(); !line.empty())
      std::fprintf(stderr, "%s: %s\n", mode, line.c_str());
    if (const std::string line = s.stats->driftLine(); !line.empty())
      std::fprintf(stderr, "%s: %s\n", mode, line.c_str());
  }
}

// The tracker for `o` (the AAM with a 2.5D person model unless --tracker dlib); nullopt when it
// cannot be made (the error is reported).
std::optional<std::unique_ptr<analysis::FitTracker>> makeTracker(
    const char* mode, const core::Config& config, const RunOptions& o,
    const std::shared_ptr<const analysis::PersonModel>& person, CommandContext& context) {
  if (o.tracker == "aam" && !person) {
    context.fail("--tracker aam needs a person model (--person m.model)", 2);
    return std::nullopt;
  }
  analysis::FitTrackerOptions trackerOptions;
  // The AAM tracks when the person model can (a 2.5D shape model), unless dlib is asked for.
  trackerOptions.useAam = o.tracker != "dlib" && person && person->hasShapeModel();
  if (o.tracker == "aam" && !person->hasShapeModel()) {
    context.fail(o.person + ": person model has no 2.5D shape model (calibrated by an older "
                 "mimic or with --tracker dlib): calibrate again to track with the AAM");
    return std::nullopt;
  }
  if (person && !person->hasShapeModel() && o.tracker.empty())
    spdlog::warn("{}: no 2.5D shape model in this person model (calibrate again to track with "
                 "the AAM); tracking with dlib",
                 o.person);
  auto tracker = analysis::FitTracker::create(config.tracker, person, trackerOptions);
  if (!tracker) {
    context.fail(tracker.error().message);
    return std::nullopt;
  }
  std::fprintf(stderr, "%s: tracker: %s\n", mode,
               (*tracker)->source() == analysis::FitSource::kAam
                   ? "2.5D AAM fitter (dlib re-initialises)"
                   : "dlib shape predictor");
  return std::move(*tracker);
}

}  // namespace

// Shared tail of replay, live, read and record: tracker, person model, pipeline, summary, exit code.
void run(const char* mode, capture::FrameSource& source, const core::Config& config,
         const RunOptions& o, bool live, CommandContext& context, bool readLayout) {
  std::optional<analysis::ExpressionReader> reader;
  std::shared_ptr<const analysis::PersonModel> person;
  if (!o.person.empty()) {
    auto model = analysis::loadPersonModel(o.person);
    if (!model) return context.fail(model.error().message);
    person = std::make_shared<const analysis::PersonModel>(std::move(*model));
    auto created = analysis::ExpressionReader::create(person);
    if (!created) return context.fail(o.person + ": " + created.error().message);
    reader.emplace(std::move(*created));
  }
  PipelineOptions options;
  std::unique_ptr<analysis::FitTracker> tracker;
  if (o.recorded) {
    // The session's own analysis: no tracker; the reading needs the recorded appearance.
    const RecordedAnalysis& rec = *o.recorded;
    if (reader && rec.okFrames() > 0) {
      const int modes = static_cast<int>(reader->model().aam.appearance.numModes());
      if (rec.appearanceSize() == 0)
        return context.fail(rec.path() + ": the recorded analysis has no appearance vectors "
                            "(recorded without --person): replay with --analysis rerun to read "
                            "expressions with " + o.person);
      if (rec.appearanceSize() != modes)
        return context.fail(rec.path() + ": the recorded appearance vectors have " +
                            std::to_string(rec.appearanceSize()) + " values, but " + o.person +
                            " has " + std::to_string(modes) +
                            " (recorded with another person model): replay with --analysis rerun");
    }
    std::fprintf(stderr, "%s: analysis: recorded (%s: %zu frames, %lld tracked)\n", mode,
                 rec.path().c_str(), rec.size(), static_cast<long long>(rec.okFrames()));
    if (rec.tornBytes() > 0)
      spdlog::warn("{}: ignored a torn last line ({} bytes; the recorder was killed?)", rec.path(),
                   rec.tornBytes());
    options.recorded = o.recorded.get();
  } else {
    auto created = makeTracker(mode, config, o, person, context);
    if (!created) return;
    tracker = std::move(*created);
  }
  options.reader = reader ? &*reader : nullptr;
  options.readLayout = readLayout;
  options.viewSize = {o.viewSize.at(0), o.viewSize.at(1)};
  options.avatar = o.avatar;
  options.outputs = o.outputs;
  options.live = live;
  options.paced = live || o.pace == "realtime";  // replayFile resolves "auto"
  options.headless = o.headless;
  options.outPath = o.out;
  options.tracePath = o.trace;
  options.maxFrames = o.maxFrames;
  options.onCaptured = o.onCaptured;
  options.traceAppend = o.traceAppend;
  options.reportEveryUs = static_cast<int64_t>(o.reportEveryS * 1e6);
  options.title = std::string("mimic ") + mode + " - " + source.describe();
  if (o.beforeStart) {
    if (auto ready = o.beforeStart(); !ready) return context.fail(ready.error().message);
  }
  installInterruptHandlers();
  auto summary = runPipeline(source, tracker.get(), config, options);
  if (!summary) return context.fail(summary.error().message);
  printSummary(mode, *summary, o);
  if (summary->sourceError) context.fail(summary->sourceError->message);
}

namespace {

// replay and read of a file: pacing, display check, source, run.
void replayFile(const char* mode, const std::string& video, const RunOptions& o,
                CommandContext& context, bool readLayout) {
  const core::Config* config = context.config();
  if (!config) return;
  if (!o.headless && std::getenv("DISPLAY") == nullptr && std::getenv("WAYLAND_DISPLAY") == nullptr)
    return context.fail("no display to open a window on: use --headless --out file.mp4");
  std::string pace = o.pace.empty() ? config->pipeline.pacing : o.pace;
  if (pace == "auto") pace = o.headless ? "fast" : "realtime";
  const capture::Pacing pacing = pace == "fast" ? capture::Pacing::kFast : capture::Pacing::kRealtime;
  const bool session = capture::SessionSource::isSession(video);  // a `mimic record` folder
  RunOptions opts = o;
  opts.pace = pace;  // resolved: the pipeline skips stale frames in a paced window
  if (o.analysis == "recorded") {
    if (!session)
      return context.fail("--analysis recorded needs a session folder from `mimic record` (it "
                          "replays the session's " + std::string(capture::kSessionTrace) +
                          "); " + video + " is not one", 2);
    if (o.loop > 1)
      return context.fail("--analysis recorded plays a session once: drop --loop, or re-run the "
                          "analysis (--analysis rerun)", 2);
    if (!o.tracker.empty())
      return context.fail("--tracker does nothing with --analysis recorded (no frame is tracked)",
                          2);
    auto recorded = RecordedAnalysis::load(
        (std::filesystem::path(video) / capture::kSessionTrace).string());
    if (!recorded) return context.fail(recorded.error().message);
    opts.recorded = std::make_shared<const RecordedAnalysis>(std::move(*recorded));
  }
  bool noted = false;
  // Each pass of --loop opens the recording afresh.
  auto open = [&]() -> core::Result<std::unique_ptr<capture::FrameSource>> {
    if (session) {
      auto opened = capture::SessionSource::open(video, pacing);
      if (!opened) return std::unexpected(opened.error());
      if (!noted && !(*opened)->recoveryNote().empty()) spdlog::warn("{}", (*opened)->recoveryNote());
      noted = true;
      return std::unique_ptr<capture::FrameSource>(std::move(*opened));
    }
    auto opened = capture::VideoFileSource::open(video, pacing);
    if (!opened) {
      std::error_code ec;
      if (std::filesystem::is_directory(video, ec))  // neither images nor a session
        return std::unexpected(core::Error{opened.error().message +
                                           "; not a recorded session either (no " +
                                           capture::kSessionJson + ")"});
      return std::unexpected(opened.error());
    }
    return std::unique_ptr<capture::FrameSource>(std::move(*opened));
  };
  if (o.loop > 1) {
    auto looped = capture::LoopingSource::open(open, o.loop);
    if (!looped) return context.fail(looped.error().message);
    RunOptions soak = opts;
    if (soak.reportEveryS <= 0) soak.reportEveryS = 60;  // a soak run reports every minute
    return run(mode, **looped, *config, soak, /*live=*/false, context, readLayout);
  }
  auto source = open();
  if (!source) return context.fail(source.error().message);
  run(mode, **source, *config, opts, /*live=*/false, context, readLayout);
}

}  // namespace

void addCameraOptions(CLI::App* cmd, CameraArgs& a) {
  cmd->add_option("--device", a.device, "Camera device (default: config camera.device)");
  cmd->add_option("--format", a.format, "Pixel format: auto, mjpeg or yuyv")
      ->check(CLI::IsMember({"auto", "mjpeg", "yuyv"}));
  cmd->add_option("--size", a.size, "Requested resolution, e.g. --size 640 480")->expected(2);
  cmd->add_option("--fps", a.fps, "Requested frame rate")->check(CLI::Range(1, 240));
}

std::optional<core::Config> configWithCamera(const CameraArgs& a, CommandContext& context) {
  const core::Config* loaded = context.config();
  if (!loaded) return std::nullopt;
  core::Config config = *loaded;
  if (!a.device.empty()) config.camera.device = a.device;
  if (!a.format.empty()) config.camera.format = a.format;
  if (a.size.size() == 2) {
    config.camera.width = a.size[0];
    config.camera.height = a.size[1];
  }
  if (a.fps > 0) config.camera.fps = a.fps;
  return config;
}

namespace {

void runCamera(const char* mode, const CameraArgs& a, const RunOptions& o,
               CommandContext& context, bool readLayout) {
  const std::optional<core::Config> config = configWithCamera(a, context);
  if (!config) return;
  auto source = capture::V4l2Source::open(config->camera);
  if (!source) return context.fail(source.error().message);
  run(mode, **source, *config, o, /*live=*/true, context, readLayout);
}

}  // namespace

void registerReplayCommands(CLI::App& app, CommandContext& context) {
  {
    auto video = std::make_shared<std::string>();
    auto o = std::make_shared<RunOptions>();
    CLI::App* cmd = app.add_subcommand(
        "replay", "Play a recorded video or image sequence through the tracking pipeline");
    cmd->add_option("video", *video,
                    "Video file, image-sequence pattern (frames/%04d.png), folder of images, or "
                    "a session folder from `mimic record` (holds session.json)")
        ->required();
    addRunOptions(cmd, *o);
    cmd->add_option("--pace", o->pace,
                    "realtime (recorded frame rate) or fast (as fast as possible); default: "
                    "config pipeline.pacing, auto = realtime in a window, fast headless")
        ->check(CLI::IsMember({"realtime", "fast"}));
    cmd->add_option("--analysis", o->analysis,
                    "For a session folder: rerun (the default: track and fit the recorded frames "
                    "again) or recorded (use the analysis the session recorded, its trace.jsonl: "
                    "the live run's landmarks, pose and appearance, no tracking; frames the live "
                    "run dropped are skipped)")
        ->check(CLI::IsMember({"rerun", "recorded"}));
    cmd->add_option("--loop", o->loop,
                    "Play the recording this many times in a row (a soak run; reports every "
                    "minute unless --report-every says otherwise)")
        ->check(CLI::Range(1, 1000000));
    cmd->callback([&context, video, o] { replayFile("replay", *video, *o, context, false); });
  }
  {
    auto o = std::make_shared<RunOptions>();
    auto camera = std::make_shared<CameraArgs>();
    CLI::App* cmd = app.add_subcommand("live", "Track a V4L2 webcam in real time");
    addCameraOptions(cmd, *camera);
    addRunOptions(cmd, *o);
    cmd->callback([&context, o, camera] { runCamera("live", *camera, *o, context, false); });
  }
  {
    auto video = std::make_shared<std::string>();
    auto o = std::make_shared<RunOptions>();
    auto camera = std::make_shared<CameraArgs>();
    auto live = std::make_shared<bool>(false);
    CLI::App* cmd = app.add_subcommand(
        "read", "Expression reading: the face's point on the person's manifold (thesis 6.2)");
    cmd->add_option("video", *video, "Video file, image-sequence pattern or folder (or --live)");
    cmd->add_flag("--live", *live, "Read the webcam instead of a file");
    addCameraOptions(cmd, *camera);
    addRunOptions(cmd, *o, /*personRequired=*/true);
    cmd->add_option("--pace", o->pace, "realtime or fast (files; default as for replay)")
        ->check(CLI::IsMember({"realtime", "fast"}));
    cmd->callback([&context, video, o, camera, live] {
      if (*live == !video->empty())
        return context.fail("read: give either a video or --live", 2);
      if (*live) runCamera("read", *camera, *o, context, true);
      else replayFile("read", *video, *o, context, true);
    });
  }
  registerRecordCommand(app, context);
}

}  // namespace mimic::app
