// Old dynamics files keep loading (issue 13, item 5): tests/fixtures/dynamics_v1.json is a small
// "mimic-dynamics" version-1 file written by saveDynamics from the values set in smallParams()
// below (two axes, one noise cluster). Loading it must give those values back, so a change of
// writer and reader together cannot silently break users' files. MIMIC_WRITE_FIXTURES=1 writes it
// only while the format is still version 1.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "avatar/motion/dynamics_params.h"

namespace mimic::avatar {
namespace {

const std::string kFixture = std::string(MIMIC_SOURCE_DIR) + "/tests/fixtures/dynamics_v1.json";

DynamicsParams smallParams() {
  DynamicsParams p;
  for (int i = 0; i < kMarkers; ++i) p.neutral[i] = {0.5 * i - 17, 0.25 * i - 8};
  AxisDynamics lip;
  lip.marker = 48;
  lip.direction = {1, 0};
  lip.model.alpha = {0.3};
  lip.model.b = {0.1, 0.05};
  lip.model.n.scales = {0.05, 0.2};
  lip.model.n.coeffs = {0.05, 0.65, 0.3};
  lip.source = "axis";
  lip.trainTransitions = 12;
  lip.cluster = 0;
  lip.medianDurationS = 0.36;
  lip.amplitudeScale = 0.08;
  AxisDynamics jaw;
  jaw.marker = 57;
  jaw.direction = {0, 1};
  jaw.model.b = {0.25};
  jaw.model.n.coeffs = {1.0};
  jaw.source = "region:mouth/scaled";
  jaw.trainTransitions = 30;
  jaw.cluster = 0;
  jaw.medianDurationS = 0.52;
  jaw.amplitudeScale = 0.12;
  p.axes = {lip, jaw};
  NoiseCluster c;
  c.markers = {48, 57};
  c.ar = {{0.6, 0.2, -0.25}, 0.06};
  p.clusters = {c};
  p.noiseFit = {0.2, 0.003, 0.7, 4.5, 42, true};
  p.training = {{"recordings", 2}};
  return p;
}

TEST(DynamicsFixture, Version1FileLoadsWithTheValuesItWasWrittenFrom) {
  if (const char* w = std::getenv("MIMIC_WRITE_FIXTURES"); w && std::string(w) == "1") {
    ASSERT_EQ(kDynamicsFormatVersion, 1) << "the fixture is a version-1 file";
    ASSERT_TRUE(saveDynamics(smallParams(), kFixture).has_value());
  }
  // By another route than the reader: the raw JSON says version 1.
  std::ifstream in(kFixture);
  ASSERT_TRUE(in) << kFixture;
  const nlohmann::json raw = nlohmann::json::parse(in);
  EXPECT_EQ(raw.at("format"), "mimic-dynamics");
  EXPECT_EQ(raw.at("version"), 1);

  auto p = loadDynamics(kFixture);
  ASSERT_TRUE(p) << p.error().message;
  EXPECT_EQ(p->version, 1);
  EXPECT_EQ(p->rateHz, 25.0);
  EXPECT_EQ(p->neutral[0], Eigen::Vector2d(-17, -8));
  EXPECT_EQ(p->neutral[67], Eigen::Vector2d(16.5, 8.75));
  ASSERT_EQ(p->axes.size(), 2u);
  const AxisDynamics& lip = p->axes[0];
  EXPECT_EQ(lip.marker, 48);
  EXPECT_EQ(lip.direction, Eigen::Vector2d(1, 0));
  EXPECT_EQ(lip.model.alpha, (std::vector<double>{0.3}));
  EXPECT_EQ(lip.model.b, (std::vector<double>{0.1, 0.05}));
  EXPECT_EQ(lip.model.n.scales, (std::vector<double>{0.05, 0.2}));
  EXPECT_EQ(lip.model.n.coeffs, (std::vector<double>{0.05, 0.65, 0.3}));
  EXPECT_EQ(lip.source, "axis");
  EXPECT_EQ(lip.trainTransitions, 12);
  EXPECT_EQ(lip.medianDurationS, 0.36);
  EXPECT_EQ(lip.amplitudeScale, 0.08);
  const AxisDynamics& jaw = p->axes[1];
  EXPECT_EQ(jaw.marker, 57);
  EXPECT_EQ(jaw.direction, Eigen::Vector2d(0, 1));
  EXPECT_TRUE(jaw.model.alpha.empty());
  EXPECT_EQ(jaw.model.b, (std::vector<double>{0.25}));
  EXPECT_TRUE(jaw.model.n.isLinear());
  EXPECT_EQ(jaw.source, "region:mouth/scaled");
  EXPECT_EQ(jaw.medianDurationS, 0.52);
  EXPECT_EQ(jaw.amplitudeScale, 0.12);
  ASSERT_EQ(p->clusters.size(), 1u);
  EXPECT_EQ(p->clusters[0].markers, (std::vector<int>{48, 57}));
  EXPECT_EQ(p->clusters[0].ar.phi, (std::vector<double>{0.6, 0.2, -0.25}));
  EXPECT_EQ(p->clusters[0].ar.sigmaW, 0.06);
  EXPECT_EQ(p->noiseFit.slope, 0.2);
  EXPECT_EQ(p->noiseFit.intercept, 0.003);
  EXPECT_EQ(p->noiseFit.transitions, 42);
  EXPECT_TRUE(p->noiseFit.growsLinearly);
  EXPECT_EQ(p->training.at("recordings"), 2);
}

}  // namespace
}  // namespace mimic::avatar
