// The react rules (`--react`): parsing (errors name the file, the line, the rule and the key; the
// shipped examples parse) and the Reactor's decisions on synthetic readings with known timing:
// the held duration, the delay, the hold, the minimum intensity, the disk region, otherwise.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "avatar/drive/react_rules.h"
#include "avatar/drive/reactor.h"

namespace mimic::avatar {
namespace {

// Three directions on the disk: joy at 0 deg, sadness at 120 deg, surprise at 240 deg.
const std::vector<std::string> kLabels = {"joy", "sadness", "surprise"};
const std::vector<float> kAngles = {0.0f, 2.0f * std::numbers::pi_v<float> / 3.0f,
                                    4.0f * std::numbers::pi_v<float> / 3.0f};

analysis::ExpressionReading reading(int direction, float radius) {
  analysis::ExpressionReading r;
  r.valid = true;
  r.radius = radius;
  r.nearestDirection = radius > 0 ? direction : -1;
  const float a = kAngles[static_cast<size_t>(direction)];
  r.point = {radius * std::cos(a), radius * std::sin(a)};
  return r;
}

Reactor reactor(const std::string& toml) {
  auto rules = parseReactRules(toml, "test.toml");
  EXPECT_TRUE(rules) << rules.error().message;
  auto r = Reactor::create(*rules, kLabels, kAngles);
  EXPECT_TRUE(r) << r.error().message;
  return std::move(*r);
}

std::string parseError(const std::string& toml) {
  auto rules = parseReactRules(toml, "bad.toml");
  EXPECT_FALSE(rules) << toml;
  return rules ? "" : rules.error().message;
}

constexpr int64_t kMs = 1000;

TEST(ReactRules, ParsesEveryKey) {
  auto rules = parseReactRules(R"(
otherwise = "neutral"
[[rule]]
name = "a"
label = "sadness"
angle = [100, 140.5]
radius = [0.2, 0.9]
min_intensity = 0.3
held = 0.5
target = [0.25, -0.5]
delay = 1
hold = 2.5
[[rule]]
name = "b"
min_intensity = 0.1
target = "joy"
target_intensity = 0.4
)", "t.toml");
  ASSERT_TRUE(rules) << rules.error().message;
  EXPECT_EQ(rules->otherwise, ReactOtherwise::kNeutral);
  ASSERT_EQ(rules->rules.size(), 2u);
  const ReactRule& a = rules->rules[0];
  EXPECT_EQ(a.name, "a");
  EXPECT_EQ(a.label, "sadness");
  ASSERT_TRUE(a.angleDeg && a.radius && a.targetPoint);
  EXPECT_FLOAT_EQ((*a.angleDeg)[1], 140.5f);
  EXPECT_FLOAT_EQ((*a.radius)[0], 0.2f);
  EXPECT_FLOAT_EQ(a.minIntensity, 0.3f);
  EXPECT_DOUBLE_EQ(a.heldS, 0.5);
  EXPECT_FLOAT_EQ(a.targetPoint->y, -0.5f);
  EXPECT_DOUBLE_EQ(a.delayS, 1.0);
  EXPECT_DOUBLE_EQ(a.holdS, 2.5);
  EXPECT_EQ(rules->rules[1].targetLabel, "joy");
  EXPECT_FLOAT_EQ(rules->rules[1].targetIntensity, 0.4f);
}

TEST(ReactRules, ErrorsNameTheFileTheRuleAndTheKey) {
  const std::string unknown = parseError("[[rule]]\nname = \"x\"\nlabel = \"joy\"\ntarget = \"joy\"\nspeed = 2\n");
  EXPECT_NE(unknown.find("bad.toml:5: rule 'x': speed: unknown key"), std::string::npos) << unknown;
  const std::string type = parseError("[[rule]]\nname = \"late\"\nlabel = \"joy\"\ntarget = \"joy\"\nhold = \"long\"\n");
  EXPECT_NE(type.find("bad.toml:5: rule 'late': hold: expected seconds"), std::string::npos) << type;
  EXPECT_NE(type.find("\"long\""), std::string::npos) << type;
  const std::string point = parseError("[[rule]]\nname = \"p\"\nlabel = \"joy\"\ntarget = [0.9, 0.9]\n");
  EXPECT_NE(point.find("rule 'p': target: expected a disk point inside the unit disk"), std::string::npos) << point;
  EXPECT_NE(parseError("[[rule]]\nlabel = \"joy\"\ntarget = \"joy\"\n").find("rule 1: name: missing"), std::string::npos);
  EXPECT_NE(parseError("[[rule]]\nname = \"t\"\nlabel = \"joy\"\n").find("rule 't': target: missing"), std::string::npos);
  EXPECT_NE(parseError("[[rule]]\nname = \"c\"\ntarget = \"joy\"\n").find("rule 'c': no condition"), std::string::npos);
  EXPECT_NE(parseError("otherwise = \"copy\"\n[[rule]]\nname = \"c\"\nlabel = \"joy\"\ntarget = \"joy\"\n")
                .find("bad.toml:1: otherwise: expected \"mirror\" or \"neutral\""),
            std::string::npos);
  EXPECT_NE(parseError("otherwise = \"mirror\"\n").find("no [[rule]]"), std::string::npos);
  EXPECT_NE(parseError("[[rule]]\nname = \"s\"\nlabel = ").find("bad.toml:3: syntax error"), std::string::npos);
  EXPECT_NE(parseError("mood = 1\n[[rule]]\nname = \"c\"\nlabel = \"joy\"\ntarget = \"joy\"\n").find("bad.toml:1: mood: unknown key"),
            std::string::npos);
}

TEST(ReactRules, LabelsAreCheckedAgainstThePersonModel) {
  auto typo = parseReactRules("[[rule]]\nname = \"x\"\nlabel = \"sadnes\"\ntarget = \"joy\"\n", "f.toml");
  ASSERT_TRUE(typo);
  auto r = Reactor::create(*typo, kLabels, kAngles);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("f.toml: rule 'x': label: unknown label \"sadnes\" (this person "
                                   "model's labels: joy, sadness, surprise"),
            std::string::npos)
      << r.error().message;
  auto target = parseReactRules("[[rule]]\nname = \"y\"\nlabel = \"joy\"\ntarget = \"happy\"\n", "f.toml");
  ASSERT_TRUE(target);
  auto t = Reactor::create(*target, kLabels, kAngles);
  ASSERT_FALSE(t);
  EXPECT_NE(t.error().message.find("rule 'y': target: unknown label \"happy\""), std::string::npos);
  // A basic emotion this person has no direction for: the rule is off, and a note says so.
  auto anger = parseReactRules("[[rule]]\nname = \"z\"\nlabel = \"anger\"\ntarget = \"surprise\"\n"
                               "[[rule]]\nname = \"w\"\nlabel = \"joy\"\ntarget = \"joy\"\n", "f.toml");
  ASSERT_TRUE(anger);
  std::vector<std::string> notes;
  auto a = Reactor::create(*anger, kLabels, kAngles, &notes);
  ASSERT_TRUE(a) << a.error().message;
  EXPECT_EQ(a->ruleCount(), 1u);
  EXPECT_EQ(a->ruleName(0), "w");
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("rule 'z' is off"), std::string::npos) << notes[0];
}

TEST(ReactRules, ALabelSeveralDirectionsHaveMatchesAnyAndAimsAtTheFirst) {
  const std::vector<std::string> labels = {"joy", "sadness", "joy"};
  auto rules = parseReactRules("[[rule]]\nname = \"j\"\nlabel = \"joy\"\ntarget = \"joy\"\n"
                               "target_intensity = 0.5\n", "f.toml");
  ASSERT_TRUE(rules);
  std::vector<std::string> notes;
  auto r = Reactor::create(*rules, labels, kAngles, &notes);
  ASSERT_TRUE(r) << r.error().message;
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("labels 2 directions: aiming at the first, d0"), std::string::npos) << notes[0];
  EXPECT_EQ(r->decide(reading(2, 0.5f), 0).rule, 0);  // the second "joy" direction holds too
  EXPECT_NEAR(r->decision().point.x, 0.5f, 1e-6f);    // aimed along d0 (0 degrees)
  EXPECT_NEAR(r->decision().point.y, 0.0f, 1e-6f);
}

TEST(ReactRules, TheShippedExamplesParseAndResolve) {
  // The labels a Pexels-like calibration gives (sadness and joy among others).
  for (const char* file : {"mirror-mood.toml", "contrary.toml"}) {
    const std::string path = std::string(MIMIC_SOURCE_DIR) + "/config/react/" + file;
    auto rules = loadReactRules(path);
    ASSERT_TRUE(rules) << rules.error().message;
    EXPECT_GE(rules->rules.size(), 2u) << file;
    auto r = Reactor::create(*rules, kLabels, kAngles);
    ASSERT_TRUE(r) << r.error().message;
    // Sadness and joy each have a rule in both files.
    for (int d : {0, 1}) {
      Reactor copy = *r;
      for (int64_t t = 0; t <= 5000 * kMs; t += 40 * kMs) copy.decide(reading(d, 0.8f), t);
      EXPECT_FALSE(copy.reaction().empty()) << file << " direction " << kLabels[static_cast<size_t>(d)];
    }
  }
  auto mirror = loadReactRules(std::string(MIMIC_SOURCE_DIR) + "/config/react/mirror-mood.toml");
  auto contrary = loadReactRules(std::string(MIMIC_SOURCE_DIR) + "/config/react/contrary.toml");
  ASSERT_TRUE(mirror && contrary);
  EXPECT_EQ(mirror->otherwise, ReactOtherwise::kMirror);
  EXPECT_EQ(contrary->otherwise, ReactOtherwise::kNeutral);
  // The thesis's example: anger answered with surprise.
  EXPECT_EQ(contrary->rules[0].label, "anger");
  EXPECT_EQ(contrary->rules[0].targetLabel, "surprise");
  EXPECT_FALSE(loadReactRules("/nonexistent/react.toml"));
}

TEST(Reactor, FiresAfterHeldPlusDelayAndAimsAtTheTargetLabel) {
  Reactor r = reactor(R"(
[[rule]]
name = "cheer"
label = "sadness"
held = 0.5
delay = 0.3
target = "joy"
target_intensity = 0.6
)");
  // Neutral first, then sadness from t = 1 s, observed every 40 ms.
  int64_t firedAt = -1;
  for (int64_t t = 0; t <= 3000 * kMs; t += 40 * kMs) {
    const ReactDecision& d = r.decide(t < 1000 * kMs ? reading(0, 0) : reading(1, 0.7f), t);
    if (t < 1800 * kMs) {
      EXPECT_EQ(d.kind, ReactDecision::Kind::kMirror) << t;
      EXPECT_TRUE(r.reaction().empty()) << t;
    }
    if (d.rule >= 0 && firedAt < 0) firedAt = t;
  }
  // Onset 1.0 s + held 0.5 s + delay 0.3 s = 1.8 s: the first observation at or after it.
  EXPECT_EQ(firedAt, 1800 * kMs);
  EXPECT_EQ(r.reaction(), "cheer");
  EXPECT_EQ(r.decision().kind, ReactDecision::Kind::kPoint);
  EXPECT_NEAR(r.decision().point.x, 0.6f, 1e-6f);  // joy's direction, at 0.6
  EXPECT_NEAR(r.decision().point.y, 0.0f, 1e-6f);
}

TEST(Reactor, AHeldDurationIsBrokenByAGapAndStartsAgain) {
  Reactor r = reactor("[[rule]]\nname = \"s\"\nlabel = \"sadness\"\nheld = 1.0\ntarget = \"joy\"\n");
  // Sad 0 .. 0.8 s, one neutral frame at 0.84 s, sad again from 0.88 s: fires at 1.88 s.
  int64_t firedAt = -1;
  for (int64_t t = 0; t <= 3000 * kMs && firedAt < 0; t += 40 * kMs) {
    const bool gap = t == 840 * kMs;
    if (r.decide(gap ? reading(0, 0) : reading(1, 0.5f), t).rule >= 0) firedAt = t;
  }
  EXPECT_EQ(firedAt, 1880 * kMs);
  // A face not read breaks it too.
  Reactor q = reactor("[[rule]]\nname = \"s\"\nlabel = \"sadness\"\nheld = 0.2\ntarget = \"joy\"\n");
  q.decide(reading(1, 0.5f), 0);
  q.decide(analysis::ExpressionReading{}, 100 * kMs);
  EXPECT_LT(q.decide(reading(1, 0.5f), 250 * kMs).rule, 0);
  EXPECT_EQ(q.decide(reading(1, 0.5f), 450 * kMs).rule, 0);
}

TEST(Reactor, HoldKeepsTheReactionAfterTheConditionEnds) {
  Reactor r = reactor("[[rule]]\nname = \"h\"\nlabel = \"joy\"\nhold = 1.0\ntarget = \"sadness\"\n");
  EXPECT_EQ(r.decide(reading(0, 0.6f), 0).rule, 0);  // held 0, delay 0: at once
  // The condition stops at 0.2 s; the reaction lasts until 1.0 s after it started.
  for (int64_t t = 200 * kMs; t < 1000 * kMs; t += 40 * kMs)
    EXPECT_EQ(r.decide(reading(1, 0.6f), t).rule, 0) << t;
  EXPECT_EQ(r.decide(reading(1, 0.6f), 1000 * kMs).kind, ReactDecision::Kind::kMirror);
  EXPECT_TRUE(r.reaction().empty());
  // While the condition still holds after the hold, the reaction goes on.
  Reactor q = reactor("[[rule]]\nname = \"h\"\nlabel = \"joy\"\nhold = 0.5\ntarget = \"sadness\"\n");
  for (int64_t t = 0; t <= 3000 * kMs; t += 40 * kMs) EXPECT_EQ(q.decide(reading(0, 0.6f), t).rule, 0);
}

TEST(Reactor, ADecidedReactionIsGivenEvenIfTheConditionStopsDuringTheDelay) {
  Reactor r = reactor("[[rule]]\nname = \"d\"\nlabel = \"joy\"\ndelay = 0.5\nhold = 0.3\ntarget = \"sadness\"\n");
  EXPECT_LT(r.decide(reading(0, 0.6f), 0).rule, 0);               // triggered, pending
  EXPECT_LT(r.decide(reading(1, 0.6f), 200 * kMs).rule, 0);       // condition gone
  EXPECT_EQ(r.decide(reading(1, 0.6f), 500 * kMs).rule, 0);       // the reaction comes
  EXPECT_EQ(r.decide(reading(1, 0.6f), 760 * kMs).rule, 0);       // for its hold
  EXPECT_LT(r.decide(reading(1, 0.6f), 800 * kMs).rule, 0);
}

TEST(Reactor, MinimumIntensityAndDiskRegion) {
  const std::string region = R"(
[[rule]]
name = "left half, mid radius"
angle = [90, 270]
radius = [0.3, 0.6]
target = [0.5, 0]
)";
  Reactor r = reactor("[[rule]]\nname = \"strong joy\"\nlabel = \"joy\"\nmin_intensity = 0.5\n"
                      "target = [0, 0.5]\n" + region);
  EXPECT_LT(r.decide(reading(0, 0.4f), 0).rule, 0);
  EXPECT_EQ(r.decide(reading(0, 0.55f), 40 * kMs).rule, 0);
  EXPECT_NEAR(r.decision().point.y, 0.5f, 1e-6f);
  Reactor q = reactor(region);
  EXPECT_LT(q.decide(reading(1, 0.2f), 0).rule, 0);          // 120 deg, radius too small
  EXPECT_LT(q.decide(reading(1, 0.7f), 40 * kMs).rule, 0);   // radius too large
  EXPECT_LT(q.decide(reading(0, 0.5f), 80 * kMs).rule, 0);   // 0 deg: outside the angles
  EXPECT_EQ(q.decide(reading(2, 0.5f), 120 * kMs).rule, 0);  // 240 deg, radius 0.5
  // A wrapping range: [300, 30] holds at 0 deg, not at 120 deg.
  Reactor w = reactor("[[rule]]\nname = \"w\"\nangle = [300, 30]\ntarget = [0, 0]\n");
  EXPECT_LT(w.decide(reading(1, 0.5f), 0).rule, 0);
  EXPECT_EQ(w.decide(reading(0, 0.5f), 40 * kMs).rule, 0);
}

TEST(Reactor, OtherwiseMirrorsOrRests) {
  Reactor m = reactor("otherwise = \"mirror\"\n[[rule]]\nname = \"x\"\nlabel = \"surprise\"\ntarget = \"joy\"\n");
  const ReactDecision& d = m.decide(reading(1, 0.5f), 0);
  EXPECT_EQ(d.kind, ReactDecision::Kind::kMirror);
  EXPECT_EQ(d.rule, -1);
  Reactor n = reactor("otherwise = \"neutral\"\n[[rule]]\nname = \"x\"\nlabel = \"surprise\"\ntarget = \"joy\"\n");
  const ReactDecision& e = n.decide(reading(1, 0.5f), 0);
  EXPECT_EQ(e.kind, ReactDecision::Kind::kPoint);
  EXPECT_EQ(e.point, cv::Point2f(0, 0));
  EXPECT_EQ(e.rule, -1);
}

TEST(Reactor, TheFirstRuleInTheFileWinsAndOneReactsAtATime) {
  Reactor r = reactor(R"(
[[rule]]
name = "first"
label = "joy"
hold = 1
target = [0.1, 0]
[[rule]]
name = "second"
min_intensity = 0.1
target = [0.2, 0]
)");
  EXPECT_EQ(r.decide(reading(0, 0.5f), 0).rule, 0);
  // Still within the first's hold: the second (which holds too) waits.
  EXPECT_EQ(r.decide(reading(1, 0.5f), 500 * kMs).rule, 0);
  EXPECT_EQ(r.decide(reading(1, 0.5f), 1000 * kMs).rule, 1);
  EXPECT_EQ(r.reaction(), "second");
}

}  // namespace
}  // namespace mimic::avatar
