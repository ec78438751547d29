#include "avatar/drive/reactor.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "avatar/retarget/emfacs_labels.h"

namespace mimic::avatar {
namespace {

constexpr float kTwoPi = 2.0f * std::numbers::pi_v<float>;
bool isEmotion(const std::string& label) {
  return std::find(kEmfacsEmotions.begin(), kEmfacsEmotions.end(), label) != kEmfacsEmotions.end();
}

float wrap(float a) {  // into [0, 2 pi)
  a = std::fmod(a, kTwoPi);
  return a < 0 ? a + kTwoPi : a;
}

int64_t micros(double seconds) { return static_cast<int64_t>(std::llround(seconds * 1e6)); }

}  // namespace

core::Result<Reactor> Reactor::create(const ReactRules& rules,
                                      const analysis::ExpressionReader& reader,
                                      std::vector<std::string>* notes) {
  return create(rules, reader.model().labels, reader.directionAngles(), notes);
}

core::Result<Reactor> Reactor::create(const ReactRules& rules,
                                      std::span<const std::string> labels,
                                      std::span<const float> anglesRad,
                                      std::vector<std::string>* notes) {
  std::string known;
  for (size_t i = 0; i < labels.size(); ++i)
    if (std::find(labels.begin(), labels.begin() + i, labels[i]) == labels.begin() + i)
      known += (known.empty() ? "" : ", ") + labels[i];
  // The directions labelled `label`; an error for a label that is no emotion's either.
  auto directions = [&](const ReactRule& rule, const char* key, const std::string& label,
                        std::vector<int>& out) -> core::Result<void> {
    for (size_t i = 0; i < labels.size(); ++i)
      if (labels[i] == label) out.push_back(static_cast<int>(i));
    if (!out.empty() || isEmotion(label)) return {};
    return core::fail(rules.source + ": rule '" + rule.name + "': " + key + ": unknown label \"" +
                      label + "\" (this person model's labels: " + known +
                      "; `mimic label` renames them)");
  };
  Reactor r;
  r.otherwise_ = rules.otherwise;
  for (const ReactRule& in : rules.rules) {
    Rule out;
    out.name = in.name;
    std::string missing;  // a basic emotion this person model has no direction for
    if (!in.label.empty()) {
      if (auto ok = directions(in, "label", in.label, out.directions); !ok)
        return std::unexpected(ok.error());
      out.anyDirection = false;
      if (out.directions.empty()) missing = "label \"" + in.label + "\"";
    }
    if (in.targetPoint) {
      out.target = *in.targetPoint;
    } else {
      std::vector<int> target;
      if (auto ok = directions(in, "target", in.targetLabel, target); !ok)
        return std::unexpected(ok.error());
      if (target.empty()) {
        if (missing.empty()) missing = "target \"" + in.targetLabel + "\"";
      } else {
        if (target.size() > 1 && notes)
          notes->push_back(rules.source + ": rule '" + in.name + "': target \"" + in.targetLabel +
                           "\" labels " + std::to_string(target.size()) +
                           " directions: aiming at the first, d" + std::to_string(target[0]) +
                           " (`mimic label` renames the others; or give a disk point)");
        const float a = anglesRad[static_cast<size_t>(target[0])];
        out.target = {in.targetIntensity * std::cos(a), in.targetIntensity * std::sin(a)};
      }
    }
    if (!missing.empty()) {
      if (notes)
        notes->push_back(rules.source + ": rule '" + in.name + "' is off: this person model has "
                         "no direction for its " + missing + " (labels: " + known + ")");
      continue;
    }
    if (in.angleDeg) {
      out.angle = true;
      const float from = wrap((*in.angleDeg)[0] * std::numbers::pi_v<float> / 180.0f);
      const float to = wrap((*in.angleDeg)[1] * std::numbers::pi_v<float> / 180.0f);
      out.angleFrom = from;
      out.angleSpan = (*in.angleDeg)[1] - (*in.angleDeg)[0] >= 360.0f ? kTwoPi : wrap(to - from);
    }
    if (in.radius) {
      out.radius = true;
      out.radiusLo = (*in.radius)[0];
      out.radiusHi = (*in.radius)[1];
    }
    out.minIntensity = in.minIntensity;
    out.heldUs = micros(in.heldS);
    out.delayUs = micros(in.delayS);
    out.holdUs = micros(in.holdS);
    r.rules_.push_back(std::move(out));
  }
  return r;
}

bool Reactor::holds(const Rule& r, const analysis::ExpressionReading& reading) const {
  if (!reading.valid || reading.radius < r.minIntensity) return false;
  if (!r.anyDirection &&
      std::find(r.directions.begin(), r.directions.end(), reading.nearestDirection) ==
          r.directions.end())
    return false;
  if (r.radius && (reading.radius < r.radiusLo || reading.radius > r.radiusHi)) return false;
  if (r.angle) {
    if (reading.radius <= 0) return false;  // the neutral has no angle
    const float a = wrap(std::atan2(reading.point.y, reading.point.x));
    if (wrap(a - r.angleFrom) > r.angleSpan) return false;
  }
  return true;
}

const ReactDecision& Reactor::decide(const analysis::ExpressionReading& reading, int64_t tUs) {
  for (Rule& r : rules_) {
    if (!holds(r, reading)) r.onsetUs = -1;
    else if (r.onsetUs < 0) r.onsetUs = tUs;
  }
  // The active reaction ends once its hold is over and its condition no longer holds.
  if (active_ >= 0) {
    const Rule& r = rules_[static_cast<size_t>(active_)];
    if (tUs - startUs_ >= r.holdUs && r.onsetUs < 0) active_ = -1;
  }
  if (active_ < 0 && pending_ < 0) {
    for (size_t i = 0; i < rules_.size(); ++i) {
      const Rule& r = rules_[i];
      if (r.onsetUs >= 0 && tUs - r.onsetUs >= r.heldUs) {
        pending_ = static_cast<int>(i);
        startUs_ = r.onsetUs + r.heldUs + r.delayUs;  // on the observations' clock
        break;
      }
    }
  }
  if (pending_ >= 0 && tUs >= startUs_) {
    active_ = pending_;
    pending_ = -1;
  }
  if (active_ >= 0) {
    decision_ = {ReactDecision::Kind::kPoint, rules_[static_cast<size_t>(active_)].target, active_};
  } else if (otherwise_ == ReactOtherwise::kNeutral) {
    decision_ = {ReactDecision::Kind::kPoint, {0, 0}, -1};
  } else {
    decision_ = {ReactDecision::Kind::kMirror, reading.point, -1};
  }
  return decision_;
}

}  // namespace mimic::avatar
