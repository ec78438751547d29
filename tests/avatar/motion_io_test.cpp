// Boundaries of the motion module: trace reading and the dynamics file, with exact errors.
#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <sstream>

#include "avatar/learning/landmark_track.h"
#include "avatar/motion/dynamics_params.h"
#include "avatar/motion/motion_models.h"

namespace mimic::avatar {
namespace {

std::string okLine(int seq, long ts, double x0 = 1.5) {
  std::string s = "{\"seq\":" + std::to_string(seq) + ",\"ts_us\":" + std::to_string(ts) +
                  ",\"status\":\"ok\",\"landmarks\":[";
  for (int i = 0; i < kMarkers; ++i) {
    std::ostringstream p;
    p << (i ? "," : "") << "[" << (i == 0 ? x0 : 10.0 + i) << "," << 20.0 + i << "]";
    s += p.str();
  }
  return s + "],\"detector_ran\":true,\"timings_us\":{\"detect\":12}}";
}

std::string lostLine(int seq, long ts) {
  return "{\"seq\":" + std::to_string(seq) + ",\"ts_us\":" + std::to_string(ts) +
         ",\"status\":\"lost\",\"landmarks\":[],\"detector_ran\":true,\"timings_us\":{}}";
}

core::Result<LandmarkTrack> parse(const std::string& text) {
  std::istringstream in(text);
  return parseLandmarkTrack(in, "dir/t.jsonl");
}

TEST(LandmarkTrack, ReadsOkAndLostFrames) {
  auto t = parse(okLine(0, 0, 3.25) + "\n" + lostLine(1, 40000) + "\n\n" + okLine(2, 80000) + "\n");
  ASSERT_TRUE(t) << t.error().message;
  EXPECT_EQ(t->name, "t");
  ASSERT_EQ(t->size(), 3u);
  EXPECT_EQ(t->okCount(), 2u);
  EXPECT_EQ(t->ok[1], 0);
  EXPECT_EQ(t->timestampsUs[2], 80000);
  EXPECT_DOUBLE_EQ(t->landmarksPx[0][0].x(), 3.25);
  EXPECT_DOUBLE_EQ(t->landmarksPx[0][67].y(), 87.0);
  EXPECT_DOUBLE_EQ(t->landmarksPx[1][5].x(), 0.0);
}

TEST(LandmarkTrack, ErrorsNameFileAndLine) {
  struct Case {
    std::string text, error;
  };
  const Case cases[] = {
      {okLine(0, 0) + "\n{\"seq\":1,", "dir/t.jsonl:2: not a JSON object"},
      {"[1,2]", "dir/t.jsonl:1: not a JSON object"},
      {"{\"seq\":0,\"status\":\"ok\"}", "dir/t.jsonl:1: missing \"ts_us\""},
      {"{\"ts_us\":1.5,\"status\":\"ok\"}", "dir/t.jsonl:1: \"ts_us\" is not an integer"},
      {"{\"ts_us\":5}", "dir/t.jsonl:1: missing \"status\""},
      {"{\"ts_us\":5,\"status\":\"gone\"}",
       "dir/t.jsonl:1: \"status\" must be \"ok\", \"lost\" or \"not_converged\", got \"gone\""},
      {"{\"ts_us\":5,\"status\":\"ok\",\"landmarks\":[[1,2],[3,4]]}",
       "dir/t.jsonl:1: \"landmarks\" must hold 68 points, got 2"},
      {"{\"ts_us\":5,\"status\":\"ok\"}", "dir/t.jsonl:1: missing \"landmarks\""},
      {okLine(0, 100) + "\n" + okLine(1, 100),
       "dir/t.jsonl:2: \"ts_us\" 100 is not after the previous frame's 100"},
      {"\n\n", "dir/t.jsonl: no frames"},
  };
  for (const Case& c : cases) {
    auto t = parse(c.text);
    ASSERT_FALSE(t) << c.error;
    EXPECT_EQ(t.error().message, c.error);
  }
  std::string bad = okLine(0, 0);
  bad.replace(bad.find("[11,21]"), 7, "[11,\"a\"]");
  auto t = parse(bad);
  ASSERT_FALSE(t);
  EXPECT_EQ(t.error().message, "dir/t.jsonl:1: landmark 1 is not [x,y]");
}

TEST(LandmarkTrack, MissingFile) {
  auto t = readLandmarkTrack("/nonexistent/trace.jsonl");
  ASSERT_FALSE(t);
  EXPECT_EQ(t.error().message, "/nonexistent/trace.jsonl: cannot open trace");
}

TEST(DynamicsFile, RoundTripsExactly) {
  const DynamicsParams p = makeGenericDynamics();
  const std::string path = std::string(MIMIC_TEST_TMP) + "/motion_roundtrip.json";
  ASSERT_TRUE(saveDynamics(p, path));
  auto q = loadDynamics(path);
  ASSERT_TRUE(q) << q.error().message;
  EXPECT_EQ(toJson(*q), toJson(p));
  ASSERT_EQ(q->axes.size(), p.axes.size());
  EXPECT_EQ(q->axes[50].model.b, p.axes[50].model.b);
  EXPECT_EQ(q->clusters[4].ar.phi, p.clusters[4].ar.phi);
}

TEST(DynamicsFile, ValidationErrorsNameTheKey) {
  const nlohmann::json good = toJson(makeGenericDynamics());
  struct Case {
    std::function<void(nlohmann::json&)> edit;
    std::string error;
  };
  const Case cases[] = {
      {[](auto& j) { j["version"] = 2; }, "d.json: version: 2 is not supported (expected 1)"},
      {[](auto& j) { j.erase("version"); }, "d.json: dynamics.version: missing"},
      {[](auto& j) { j["format"] = "x"; }, "d.json: format: expected \"mimic-dynamics\""},
      {[](auto& j) { j["axes"][3]["b"] = nlohmann::json::array(); },
       "d.json: axes[3].b: expected 1..4 numbers"},
      {[](auto& j) { j["axes"][3]["marker"] = 70; }, "d.json: axes[3].marker: expected 0..67"},
      {[](auto& j) {
         j["axes"][0]["n_coeffs"] = {0.5, 0.6, -0.1};
       },
       "d.json: axes[0].n_coeffs: must be >= 0"},
      {[](auto& j) {
         j["axes"][0]["n_coeffs"] = {0.5, 0.6};
       },
       "d.json: axes[0].n_coeffs: expected one more entry than n_scales"},
      {[](auto& j) { j["axes"][0]["cluster"] = 5; }, "d.json: axes[0].cluster: expected 0..4"},
      {[](auto& j) {
         j["axes"][0]["b"] = {2.0, 2.0};
       },
       "d.json: axes[0]: model is unstable (closed-loop pole radius "},
      {[](auto& j) {
         j["clusters"][1]["ar_phi"] = {1.5, 0.0, 0.0};
       },
       "d.json: clusters[1].ar_phi: the AR process is not stationary"},
      {[](auto& j) { j["neutral"].erase(0); }, "d.json: neutral: expected 68 points"},
  };
  for (const Case& c : cases) {
    nlohmann::json j = good;
    c.edit(j);
    auto p = dynamicsFromJson(j, "d.json");
    ASSERT_FALSE(p) << c.error;
    EXPECT_EQ(p.error().message.substr(0, c.error.size()), c.error);
  }
}

TEST(DynamicsFile, LoadErrors) {
  const std::string path = std::string(MIMIC_TEST_TMP) + "/motion_bad.json";
  std::ofstream(path) << "{ not json";
  auto p = loadDynamics(path);
  ASSERT_FALSE(p);
  EXPECT_EQ(p.error().message, path + ": not valid JSON");
  EXPECT_EQ(loadDynamics("/nonexistent.json").error().message,
            "/nonexistent.json: cannot open dynamics file");
}

TEST(DynamicsFile, SummaryListsMarkersCoefficientsAndClusters) {
  const nlohmann::json s = summarizeDynamics(makeGenericDynamics());
  EXPECT_EQ(s["axes"], 88);
  EXPECT_EQ(s["markers_with_two_axes"], 20);
  ASSERT_EQ(s["markers"].size(), 68u);
  const auto& axis = s["markers"][57]["axes"][0];
  EXPECT_EQ(axis["a"].size(), 2u);
  EXPECT_EQ(axis["b"].size(), 2u);
  EXPECT_EQ(axis["n"]["coeffs"].size(), 3u);
  // Saturating N: larger amplitudes take longer.
  EXPECT_GT(axis["settling_s_by_amplitude_iod"]["0.20"].get<double>(),
            axis["settling_s_by_amplitude_iod"]["0.02"].get<double>());
  ASSERT_EQ(s["clusters"].size(), 5u);
  EXPECT_EQ(s["clusters"][0]["ar_phi"].size(), 3u);
}

TEST(DynamicsFile, ShippedDefaultsLoad) {
  const std::string path = std::string(MIMIC_SOURCE_DIR) + "/config/dynamics_default.json";
  auto p = loadDynamics(path);
  ASSERT_TRUE(p) << p.error().message;
  EXPECT_GE(p->axes.size(), 68u);
  EXPECT_GE(p->clusters.size(), 2u);
  EXPECT_TRUE(p->training.contains("recordings"));
  EXPECT_TRUE(MotionModels::create(*p, 1));
}

}  // namespace
}  // namespace mimic::avatar
