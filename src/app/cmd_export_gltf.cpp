// mimic export-gltf <trace|session> [--avatar a.glb] --out anim.glb (issue 25 item 3): the
// avatar with ONE animation made of the trace's avatar motion, keyed at the frames' timestamps
// (first frame at t = 0): morph-weight channels on every node with morph targets and the head
// node's rotation (avatar/model/gltf_animation.h). The avatar is --avatar (.glb or .gltf, kept
// whole: skins, textures, extensions) or, by default, the generated head (default_head_gltf.h);
// a trace does not record which avatar a run used. Written atomically; opens in Blender
// (File > Import > glTF 2.0) as one action.
#include <cstdio>
#include <memory>

#include "app/avatar_trace.h"
#include "app/command.h"
#include "avatar/model/gltf_export.h"

namespace mimic::app {
namespace {

struct ExportArgs {
  std::string input, avatarPath, out;
};

void runExport(const ExportArgs& a, CommandContext& context) {
  auto trace = readAvatarTrace(a.input);
  if (!trace) return context.fail(trace.error().message);
  const std::string avatarName = a.avatarPath.empty() ? "the generated head" : a.avatarPath;
  auto summary = avatar::exportGltfAnimation(trace->track, a.avatarPath, a.out);
  if (!summary) return context.fail(summary.error().message);

  const auto& s = *summary;
  std::printf("export-gltf: %s: %zu keys over %.3f s (%zu weight channels, drive %s) -> %s\n",
              trace->path.c_str(), trace->track.timesUs.size(), s.durationS,
              trace->track.channels.size(), trace->drive.empty() ? "?" : trace->drive.c_str(),
              a.out.c_str());
  std::printf(
      "export-gltf: avatar %s: weights on %d node(s), %d morph target(s): %d by name, "
      "%d by ARKit name, %d at the mesh's default weight; head rotation on node '%s'%s\n",
      avatarName.c_str(), s.weightNodes, s.targets, s.targetsByName, s.targetsByArkit,
      s.targetsDefault, s.headNode.c_str(),
      s.headAdded ? " (added: the avatar has no head node)" : "");
  if (trace->droppedRepeats > 0)
    std::printf(
        "export-gltf: note: %d line(s) dropped: their ts_us was not after the previous "
        "frame's (keys must be strictly increasing)\n",
        trace->droppedRepeats);
  if (trace->tornBytes > 0)
    std::printf("export-gltf: note: a torn last line (%lld bytes) was not read\n",
                static_cast<long long>(trace->tornBytes));
  if (s.targets > 0 && s.targetsByName + s.targetsByArkit == 0)
    std::printf(
        "export-gltf: warning: no morph target of %s has a weight in the trace: pass the "
        "run's avatar with --avatar\n",
        avatarName.c_str());
}

}  // namespace

void registerExportCommands(CLI::App& app, CommandContext& context) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* cmd = app.add_subcommand(
      "export-gltf",
      "Write the avatar with the trace's motion as one glTF animation (.glb; opens in Blender)");
  cmd->add_option("input", args->input,
                  "A trace (`mimic replay ... --trace T` with an avatar) or a session folder from "
                  "`mimic record`")
      ->required()
      ->check(CLI::ExistingPath);
  cmd->add_option("--avatar", args->avatarPath,
                  "The avatar to animate (.glb or .gltf; default: the generated head)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out, "The .glb to write")->required();
  cmd->callback([&context, args] { runExport(*args, context); });
}

}  // namespace mimic::app
