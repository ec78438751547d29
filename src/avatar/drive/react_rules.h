// React rules (`--react FILE.toml`, issue #25 item 4; thesis 6.2: "the application can
// autonomously trigger expression requests ... and the animation system will correctly compute
// the transition"): conditions on the person's reading (the point on their expression disk) ->
// a target expression the avatar takes instead of copying the face.
//
// The file (config/react/*.toml are commented examples):
//
//   otherwise = "mirror"          # when no rule fires: "mirror" (copy the face) or "neutral"
//
//   [[rule]]
//   name = "sympathy"             # shown in the HUD and the trace
//   label = "sadness"             # condition: the nearest direction's label (optional)
//   angle = [200.0, 260.0]        # and/or: the reading's angle, degrees ccw from +x (may wrap)
//   radius = [0.3, 1.0]           # and/or: its radius (intensity) range
//   min_intensity = 0.3           # the radius at least this (default 0)
//   held = 0.5                    # seconds the condition must have held (default 0)
//   target = "sadness"            # a direction's label, at target_intensity ...
//   target_intensity = 0.6        # (default 0.7)
//   # target = [0.1, -0.5]        # ... or a disk point [x, y] (|p| <= 1)
//   delay = 0.4                   # seconds after the condition has held before reacting
//   hold = 2.0                    # seconds the reaction lasts at least
//
// A rule needs a name, a target and at least one condition (label, angle, radius or
// min_intensity). Parsing checks the file alone (keys, types, ranges); the labels are checked
// against the person model's when the run starts (Reactor::create, reactor.h).
// Pure functions.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/types.hpp>

#include "core/error.h"

namespace mimic::avatar {

struct ReactRule {
  std::string name;
  // Condition on the reading (all given parts must hold).
  std::string label;                          // the nearest direction's label; "" any
  std::optional<std::array<float, 2>> angleDeg;  // [from, to], counter-clockwise, may wrap
  std::optional<std::array<float, 2>> radius;    // [lo, hi]
  float minIntensity = 0;
  double heldS = 0;
  // Target: a label at targetIntensity, or a disk point.
  std::string targetLabel;
  float targetIntensity = 0.7f;
  std::optional<cv::Point2f> targetPoint;
  double delayS = 0, holdS = 0;
};

enum class ReactOtherwise { kMirror, kNeutral };

struct ReactRules {
  std::string source;  // the file (or the name given to parseReactRules), for messages
  std::vector<ReactRule> rules;  // in the file's order: the first that fires wins
  ReactOtherwise otherwise = ReactOtherwise::kMirror;
};

// Errors name the source, the line, the rule and the key: "f.toml:7: rule 'joy back': hold:
// expected a number >= 0, got "long"".
core::Result<ReactRules> parseReactRules(const std::string& text, const std::string& sourceName);
core::Result<ReactRules> loadReactRules(const std::string& path);

}  // namespace mimic::avatar
