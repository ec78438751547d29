#include "avatar/drive/expression_solver.h"

#include "avatar/model/default_head.h"

namespace mimic::avatar {
namespace {

constexpr size_t kMinArkitChannels = 10;  // ARKit-named channels for the name route

}  // namespace

ExpressionSolver::ExpressionSolver(LandmarkRetargeter retarget, std::string route,
                                   std::vector<std::pair<int, int>> transfer,
                                   size_t solveChannels)
    : retarget_(std::move(retarget)),
      route_(std::move(route)),
      transfer_(std::move(transfer)),
      solved_(solveChannels, 0.0f) {}

core::Result<ExpressionSolver::Created> ExpressionSolver::create(const AvatarModel& model,
                                                                 bool arkitByName) {
  Created out;
  auto own = LandmarkRetargeter::create(model);
  if (own && !arkitByName) {
    out.solver.emplace(ExpressionSolver(std::move(*own), "landmark vertices", {},
                                        model.channels.size()));
    return out;
  }
  const bool haveLandmarks = own.has_value();
  const AvatarModel head = toAvatarModel(buildDefaultHead());
  std::vector<std::pair<int, int>> transfer;
  for (size_t h = 0; h < head.channels.size(); ++h)
    for (size_t a = 0; a < model.channels.size(); ++a)
      if (!head.channels[h].arkit.empty() && head.channels[h].arkit == model.channels[a].arkit)
        transfer.emplace_back(static_cast<int>(h), static_cast<int>(a));
  if (transfer.size() >= kMinArkitChannels) {
    auto onHead = LandmarkRetargeter::create(head);
    if (!onHead) return std::unexpected(onHead.error());
    out.message = model.sourcePath + ": " +
                  (haveLandmarks
                       ? "landmark vertices found automatically are not used for an ARKit avatar"
                       : "no landmark vertices") +
                  "; its ARKit-named morphs take the weights solved on the default head by name (" +
                  std::to_string(transfer.size()) + " channels)";
    const size_t channels = head.channels.size();
    out.solver.emplace(ExpressionSolver(std::move(*onHead), "ARKit names (default head)",
                                        std::move(transfer), channels));
    return out;
  }
  if (haveLandmarks) {  // found automatically, but not an ARKit avatar: solve on them after all
    out.solver.emplace(ExpressionSolver(std::move(*own), "landmark vertices", {},
                                        model.channels.size()));
    return out;
  }
  out.note = own.error().message;
  return out;
}

void ExpressionSolver::publish(std::span<float> avatarWeights) const {
  if (transfer_.empty()) {
    std::copy(solved_.begin(), solved_.end(), avatarWeights.begin());
    return;
  }
  for (const auto& [from, to] : transfer_)
    avatarWeights[static_cast<size_t>(to)] = solved_[static_cast<size_t>(from)];
}

}  // namespace mimic::avatar
