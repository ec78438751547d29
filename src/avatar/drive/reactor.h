// The reactor (`--react`): per observed reading and its timestamp, what the avatar aims at
// instead of copying the face: a rule's target disk point, or "otherwise" (mirror: the reading's
// own point; neutral: the disk's centre). The mimic drive then goes there through CMa and the
// motion models (AvatarDriver::setReactor), so the transition has human dynamics, never a jump.
//
// Per rule: the condition's onset (when it last started to hold, continuously; an invalid
// reading, i.e. a face not tracked or not read, breaks it). A rule is triggered once its
// condition has held `held` seconds; the reaction starts `delay` seconds later (even if the
// condition has stopped meanwhile: a reaction once decided is given), and lasts at least `hold`
// seconds, and as long after as the condition still holds. One reaction at a time: while one is
// pending or active no other rule triggers; among rules triggered at once, the first in the file
// wins. Labels are resolved against the person model's when the reactor is created.
// Thread safety: none; one owner (AvatarDriver). No allocation per decide().
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core/types.hpp>

#include "analysis/person_model/expression_reader.h"
#include "avatar/drive/react_rules.h"
#include "core/error.h"

namespace mimic::avatar {

struct ReactDecision {
  enum class Kind { kMirror, kPoint } kind = Kind::kMirror;
  cv::Point2f point{0, 0};  // kPoint: the disk point to aim at (a rule's, or the neutral)
  int rule = -1;            // the rule reacting, -1 for "otherwise"
};

class Reactor {
 public:
  // labels[i] and anglesRad[i]: direction i's label and disk angle (ExpressionReader::label,
  // directionAngles). Fails on a label no direction has unless it is one of the six basic
  // emotions' names (joy, sadness, surprise, fear, anger, disgust): such a rule cannot fire on
  // this person model and is dropped, and `notes` (optional) says so. A target label that
  // several directions have aims at the first of them (noted).
  static core::Result<Reactor> create(const ReactRules& rules,
                                      std::span<const std::string> labels,
                                      std::span<const float> anglesRad,
                                      std::vector<std::string>* notes = nullptr);
  static core::Result<Reactor> create(const ReactRules& rules,
                                      const analysis::ExpressionReader& reader,
                                      std::vector<std::string>* notes = nullptr);

  // One observation at tUs (the frame's timestamp; any monotonic clock).
  const ReactDecision& decide(const analysis::ExpressionReading& reading, int64_t tUs);
  // The rule reacting since the last decide(), "" for none. Points into the reactor.
  std::string_view reaction() const {
    return decision_.rule < 0 ? std::string_view{} : std::string_view(rules_[decision_.rule].name);
  }
  const ReactDecision& decision() const { return decision_; }
  size_t ruleCount() const { return rules_.size(); }
  const std::string& ruleName(size_t i) const { return rules_[i].name; }

 private:
  struct Rule {
    std::string name;
    std::vector<int> directions;  // the condition's label: the directions that have it; empty any
    bool anyDirection = true;
    bool angle = false, radius = false;
    float angleFrom = 0, angleSpan = 0;  // radians; span in [0, 2 pi]
    float radiusLo = 0, radiusHi = 1, minIntensity = 0;
    int64_t heldUs = 0, delayUs = 0, holdUs = 0;
    cv::Point2f target{0, 0};
    int64_t onsetUs = -1;  // the condition holds continuously since; -1 not holding
  };
  bool holds(const Rule& r, const analysis::ExpressionReading& reading) const;

  std::vector<Rule> rules_;
  ReactOtherwise otherwise_ = ReactOtherwise::kMirror;
  int pending_ = -1;       // triggered, waiting for its delay
  int active_ = -1;        // reacting
  int64_t startUs_ = 0;    // the pending/active reaction's start
  ReactDecision decision_;
};

}  // namespace mimic::avatar
