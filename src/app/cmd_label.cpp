// mimic label: the names of a person model's dominant directions (issue 11 item 6).
//
//   mimic label m.model                 lists each direction: disk angle, label, the emotion its
//                                       avatar pose reads as (EMFACS prototypes on the default
//                                       head's ARKit weights, emfacs_labels.h) and its top weights
//   mimic label m.model d3=surprise ... renames directions (d3 or 3), saved atomically
//   mimic label m.model --emfacs        takes every EMFACS suggestion that exists
// `read`, `replay` and the trace show the names.
#include <cmath>
#include <cstdio>
#include <numeric>
#include <spdlog/spdlog.h>

#include "analysis/person_model/person_model.h"
#include "app/command.h"
#include "app/direction_labels.h"
#include "avatar/model/default_head.h"

namespace mimic::app {
namespace {

struct LabelArgs {
  std::string model;
  std::vector<std::string> assignments;
  bool emfacs = false;
};

// "d3=surprise" or "3=surprise" -> (3, "surprise"); an error names the argument.
core::Result<std::pair<int, std::string>> parseAssignment(const std::string& a, int directions) {
  const size_t eq = a.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == a.size())
    return core::fail("'" + a + "': expected dN=name (e.g. d3=surprise)");
  std::string index = a.substr(0, eq);
  if (index[0] == 'd' || index[0] == 'D') index.erase(0, 1);
  int d = -1;
  if (index.empty() || index.find_first_not_of("0123456789") != std::string::npos ||
      (d = std::stoi(index)) >= directions)
    return core::fail("'" + a + "': no direction " + index + " (the model has d0 to d" +
                      std::to_string(directions - 1) + ")");
  const std::string name = a.substr(eq + 1);
  for (unsigned char c : name)
    if (c < 0x20 || c == 0x7f) return core::fail("'" + a + "': the name has a control character");
  return std::make_pair(d, name);
}

void runLabel(const LabelArgs& args, CommandContext& context) {
  auto model = analysis::loadPersonModel(args.model);
  if (!model) return context.fail(model.error().message);
  const int nd = static_cast<int>(model->manifold.directions.cols());
  if (nd == 0) return context.fail(args.model + ": the model has no dominant directions");
  model->labels.resize(static_cast<size_t>(nd));

  // The EMFACS reading of each direction's avatar pose on the default head (CMa at its point).
  const avatar::AvatarModel head = avatar::toAvatarModel(avatar::buildDefaultHead());
  auto readings = readDirections(*model, head);
  if (!readings) spdlog::warn("{}: no EMFACS suggestions: {}", args.model, readings.error().message);

  bool changed = false;
  if (args.emfacs && readings) {
    const std::vector<std::string> before = model->labels;
    takeEmfacsLabels(*model, *readings);
    changed = model->labels != before;
  }
  for (const std::string& a : args.assignments) {
    auto parsed = parseAssignment(a, nd);
    if (!parsed) return context.fail(args.model + ": " + parsed.error().message, 2);
    if (model->labels[parsed->first] != parsed->second)
      model->labels[parsed->first] = parsed->second, changed = true;
  }
  if (changed) {
    if (auto saved = analysis::savePersonModel(*model, args.model); !saved)
      return context.fail(saved.error().message);
  }

  for (int d = 0; d < nd; ++d) {
    const double angle =
        std::atan2(model->manifold.embedding(1, d), model->manifold.embedding(0, d)) * 180 / M_PI;
    std::printf("d%d  %6.1f deg  %-12s", d, angle,
                model->labels[d].empty() ? "(unlabelled)" : model->labels[d].c_str());
    if (readings && !(*readings)[d].scores.empty()) {
      const std::vector<avatar::EmotionScore>& scores = (*readings)[d].scores;
      const std::vector<float>& pose = (*readings)[d].pose;
      const avatar::EmotionScore& best = scores.front();
      std::printf("  EMFACS: %-8s %.2f (next %s %.2f)  ",
                  best.score >= 0.05 ? best.emotion.c_str() : "-", best.score,
                  scores[1].emotion.c_str(), scores[1].score);
      std::vector<size_t> order(pose.size());
      std::iota(order.begin(), order.end(), 0);
      std::partial_sort(order.begin(), order.begin() + 3, order.end(),
                        [&](size_t a, size_t b) { return pose[a] > pose[b]; });
      for (int k = 0; k < 3; ++k)
        std::printf(" %s %.2f", head.channels[order[k]].name.c_str(), pose[order[k]]);
    }
    std::printf("\n");
  }
  if (changed) std::fprintf(stderr, "label: wrote %s\n", args.model.c_str());
}

}  // namespace

void registerLabelCommands(CLI::App& app, CommandContext& context) {
  auto args = std::make_shared<LabelArgs>();
  CLI::App* cmd = app.add_subcommand(
      "label", "List or rename a person model's expression directions (shown by read and replay)");
  cmd->add_option("model", args->model, "Person model from `mimic calibrate`")->required();
  cmd->add_option("assignments", args->assignments, "Renames, e.g. d3=surprise d0=joy");
  cmd->add_flag("--emfacs", args->emfacs,
                "Take the emotion each direction's avatar pose reads as (EMFACS prototypes on "
                "the default head's ARKit weights) where there is one");
  cmd->callback([&context, args] { runLabel(*args, context); });
}

}  // namespace mimic::app
