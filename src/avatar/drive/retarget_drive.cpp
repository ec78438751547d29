#include "avatar/drive/retarget_drive.h"

#include <algorithm>
#include <cmath>

namespace mimic::avatar {
namespace {

constexpr double kRelaxTau = 0.3;  // s, with the face lost

}  // namespace

bool RetargetDrive::observe(const analysis::FaceFit& face, const analysis::ExpressionReading&) {
  if (face.appearance.size() != modes_) return false;
  map_.apply(face.appearance, target_);
  std::copy(target_.begin(), target_.end(), solver_.solved().begin());
  return true;
}

void RetargetDrive::step(double dt, bool lost, std::span<float> weights) {
  if (lost) {
    const float keep = static_cast<float>(std::exp(-dt / kRelaxTau));
    for (float& w : solver_.solved()) w *= keep;
  }
  solver_.publish(weights);
}

}  // namespace mimic::avatar
