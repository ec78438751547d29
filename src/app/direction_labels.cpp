#include "app/direction_labels.h"

#include "app/retarget_report.h"

namespace mimic::app {

core::Result<std::vector<DirectionReading>> readDirections(const analysis::PersonModel& m,
                                                           const avatar::AvatarModel& head) {
  auto map = defaultHeadRetargetMap(m);
  if (!map) return std::unexpected(map.error());
  const int nd = static_cast<int>(m.manifold.directions.cols());
  std::vector<DirectionReading> out(static_cast<size_t>(nd));
  for (int d = 0; d < nd; ++d) {
    DirectionReading& r = out[static_cast<size_t>(d)];
    r.pose.assign(head.channels.size(), 0.f);
    map->atDisk(m.manifold.embedding(0, d), m.manifold.embedding(1, d), r.pose);
    r.scores = avatar::scoreEmotions(head, r.pose);
    r.emfacs = avatar::emotionLabel(head, r.pose);
  }
  return out;
}

int takeEmfacsLabels(analysis::PersonModel& m, const std::vector<DirectionReading>& readings) {
  m.labels.resize(readings.size());
  int taken = 0;
  for (size_t d = 0; d < readings.size(); ++d) {
    if (readings[d].emfacs.empty()) continue;
    m.labels[d] = readings[d].emfacs;
    ++taken;
  }
  return taken;
}

}  // namespace mimic::app
