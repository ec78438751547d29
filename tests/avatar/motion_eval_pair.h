// The held-out evaluation run twice, without and with person adaptation (issue 4), for tests
// that compare the two.
#pragma once

#include <gtest/gtest.h>

#include <optional>
#include <span>
#include <string>

#include "avatar/learning/dynamics_evaluation.h"

namespace mimic::avatar::testing {

struct PlainAndAdapted {
  nlohmann::json plain, adapted;  // the two reports
};

// nullopt (with the reason as a test failure) when either evaluation fails.
inline std::optional<PlainAndAdapted> evaluatePlainAndAdapted(std::span<const LandmarkTrack> tracks,
                                                              const std::string& split) {
  EvalOptions o;
  o.split = split;
  o.adaptToPerson = false;
  auto plain = evaluateDynamics(tracks, o);
  o.adaptToPerson = true;
  auto adapted = evaluateDynamics(tracks, o);
  if (!plain || !adapted) {
    ADD_FAILURE() << (!plain ? plain.error().message : adapted.error().message);
    return std::nullopt;
  }
  return PlainAndAdapted{std::move(plain->report), std::move(adapted->report)};
}

}  // namespace mimic::avatar::testing
