// record: the live pipeline with every captured frame saved into a session folder
// (capture/session_writer.h: frames.mjpeg, timestamps.csv, trace.jsonl, session.json), flushed
// as it goes and replayable with `mimic replay <folder>`, also after the recorder was killed.
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "app/run_modes.h"
#include "capture/session_writer.h"
#include "capture/v4l2_source.h"

namespace mimic::app {
namespace {

std::string fourccText(uint32_t code) {
  std::string s;
  for (int i = 0; i < 4; ++i) s += static_cast<char>((code >> (8 * i)) & 0xFF);
  return code == 0 ? std::string() : s;
}

void recordCamera(const CameraArgs& a, const std::string& out, const RunOptions& o,
                  CommandContext& context) {
  const std::optional<core::Config> config = configWithCamera(a, context);
  if (!config) return;
  // The camera first: a missing device leaves no session folder behind.
  auto source = capture::V4l2Source::open(config->camera);
  if (!source) return context.fail(source.error().message);
  capture::SessionInfo info;
  info.mimicVersion = MIMIC_VERSION;
  info.source = (*source)->describe();
  info.device = config->camera.device;
  info.pixelFormat = fourccText((*source)->pixelFormat());
  info.width = (*source)->width();
  info.height = (*source)->height();
  info.fps = (*source)->nominalFps();
  // The session folder is created once the person model and the tracker are ready, so bad input
  // (a corrupt --person, --tracker aam without one) leaves no empty session behind.
  auto writer = std::make_shared<std::optional<capture::SessionWriter>>();
  RunOptions recording = o;
  recording.trace = out + "/" + capture::kSessionTrace;
  recording.traceAppend = true;
  recording.beforeStart = [writer, out, info]() -> core::Result<void> {
    auto created = capture::SessionWriter::create(out, info);
    if (!created) return std::unexpected(created.error());
    writer->emplace(std::move(*created));
    return {};
  };
  recording.onCaptured = [writer](const capture::Frame& frame) { return (*writer)->write(frame); };
  run("record", **source, *config, recording, /*live=*/true, context);
  if (!writer->has_value()) return;  // failed before recording (the error is reported)
  // Whatever stopped the run (Ctrl-C, a broken camera, a failed write), what was written is
  // kept and the session is closed consistently.
  if (auto finished = (**writer).finish(); !finished)
    return context.fail(finished.error().message);
  std::fprintf(stderr, "record: wrote session %s (%lld frames); replay it with: mimic replay %s\n",
               out.c_str(), static_cast<long long>((**writer).frames()), out.c_str());
}

}  // namespace

void registerRecordCommand(CLI::App& app, CommandContext& context) {
  auto o = std::make_shared<RunOptions>();
  auto camera = std::make_shared<CameraArgs>();
  auto out = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand(
      "record",
      "Track a V4L2 webcam live and record the session to a folder: every camera frame (JPEG, "
      "quality 95), its capture timestamp and the per-frame trace, flushed as they come, so a "
      "killed recording keeps its frames. Replay with `mimic replay <folder>`");
  addCameraOptions(cmd, *camera);
  cmd->add_option("--out", *out,
                  "Session folder to create, e.g. recordings/me/ (must not hold a session yet)")
      ->required();
  cmd->add_flag("--headless", o->headless, "No window: record and trace only");
  cmd->add_option("--max-frames", o->maxFrames, "Stop after this many captured frames")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--person", o->person,
                  "Person model from `mimic calibrate`: the trace also reads expressions");
  cmd->add_option("--tracker", o->tracker, "aam or dlib (as for live)")
      ->check(CLI::IsMember({"aam", "dlib"}));
  cmd->callback([&context, o, camera, out] { recordCamera(*camera, *out, *o, context); });
}

}  // namespace mimic::app
