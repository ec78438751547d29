// Motion models on real recordings (issue 4): traces are made by the mimic binary itself
// (`mimic replay --headless --trace`) from three short recordings of ../shared/recordings, so
// the test runs on a fresh machine; they are cached in MIMIC_TEST_TMP/traces/<key>, the key a
// hash of the sources that decide what the traces contain (traceSourcesKey), so changing the
// tracker, the fitting, the decoding or the trace writer makes new traces. About 30 s the first
// time (dlib tracking of 760 frames), a few seconds afterwards.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <unistd.h>

#include "avatar/learning/dynamics_evaluation.h"
#include "avatar/motion/motion_models.h"
#include "motion_eval_pair.h"

namespace mimic::avatar {
namespace {

namespace fs = std::filesystem;

// FNV-1a (64 bit) over the path and content of every source that `mimic replay --trace` output
// depends on: the tracker and fitting (src/analysis), decoding (src/capture), core, the
// pipeline, replay command and trace writer, and the configuration defaults. Hex, 16 digits.
std::string traceSourcesKey() {
  const fs::path root = MIMIC_SOURCE_DIR;
  std::vector<fs::path> files;
  for (const char* dir : {"src/analysis", "src/capture", "src/core", "config"})
    for (const auto& e : fs::recursive_directory_iterator(root / dir))
      if (e.is_regular_file()) files.push_back(e.path());
  for (const auto& e : fs::directory_iterator(root / "src/app")) {
    const std::string name = e.path().filename().string();
    if (name.starts_with("pipeline.") || name.starts_with("trace_writer.") ||
        name == "cmd_replay.cpp")
      files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  uint64_t h = 1469598103934665603ull;
  auto add = [&](const std::string& bytes) {
    for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
  };
  for (const fs::path& f : files) {
    add(fs::relative(f, root).generic_string());
    std::ifstream in(f, std::ios::binary);
    add(std::string(std::istreambuf_iterator<char>(in), {}));
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

// Returns the trace of a shared recording, making it with MIMIC_BINARY when missing; "" when it
// cannot be made (the reason in *why).
std::string traceFor(const std::string& video, std::string* why) {
  const fs::path src = fs::path(MIMIC_SHARED_DIR) / "recordings" / video;
  if (!fs::exists(src)) {
    *why = src.string() + " is missing";
    return "";
  }
  static const std::string key = traceSourcesKey();
  const fs::path dir = fs::path(MIMIC_TEST_TMP) / "traces" / key;
  fs::create_directories(dir);
  const fs::path trace = dir / (src.stem().string() + ".jsonl");
  if (fs::exists(trace)) return trace.string();
  // ctest runs test cases as parallel processes: each makes its own copy under a unique name
  // and renames it into place (atomic), so no process reads or moves another's partial file.
  const std::string mine = trace.string() + "." + std::to_string(::getpid());
  const std::string cmd = std::string("\"") + MIMIC_BINARY + "\" replay \"" + src.string() +
                          "\" --headless --trace \"" + mine + "\" > \"" + mine + ".log\" 2>&1";
  if (std::system(cmd.c_str()) != 0 || !fs::exists(mine)) {
    *why = "mimic replay failed for " + video + " (see " + mine + ".log)";
    return "";
  }
  std::error_code ec;
  fs::rename(mine, trace, ec);
  if (ec) {
    *why = "cannot move " + mine + " to " + trace.string() + ": " + ec.message();
    return "";
  }
  return trace.string();
}

class RealRecordings : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    for (const char* v :
         {"lp_d18_mouth_laugh.mp4", "pexels_langer_sad_to_joy.mp4", "single_face_smile.mp4"}) {
      std::string why;
      const std::string path = traceFor(v, &why);
      if (path.empty()) {
        skipReason_ = why;
        return;
      }
      auto t = readLandmarkTrack(path);
      ASSERT_TRUE(t) << t.error().message;
      tracks_.push_back(std::move(*t));
    }
  }
  void SetUp() override {
    // Not a skip: a fresh machine has the recordings and the binary, so this must run.
    if (!skipReason_.empty()) FAIL() << skipReason_;
  }
  static inline std::vector<LandmarkTrack> tracks_;
  static inline std::string skipReason_;
};

TEST_F(RealRecordings, HammersteinBeatsArxAndInterpolationsOnHeldOutTransitions) {
  EvalOptions o;
  o.split = "time";  // train on the first 70 % of each recording, test on the last 30 %
  auto res = evaluateDynamics(tracks_, o);
  ASSERT_TRUE(res) << res.error().message;
  const auto& r = res->report;
  const double h = r["hammerstein"]["rms_error"], a = r["arx"]["rms_error"],
               s = r["smoothstep"]["rms_error"], l = r["linear_interp"]["rms_error"];
  RecordProperty("hammerstein", std::to_string(h));
  RecordProperty("arx", std::to_string(a));
  std::printf(
      "held-out rms/amplitude: hammerstein %.4f arx %.4f smoothstep %.4f linear %.4f (n %d)\n", h,
      a, s, l, r["hammerstein"]["n_test"].get<int>());
  EXPECT_GE(r["hammerstein"]["n_test"].get<int>(), 100);
  // Measured at 0.162 / 0.172 / 0.173 / 0.180 (Debian 12 dlib 19.24, person scales). Most of
  // what is left is the unpredictable speed of each transition, not jitter (see the next test
  // and docs/dynamics.md), so the margins are several percent, not the thesis's mocap gap.
  EXPECT_LT(h, a);
  EXPECT_LT(h, s);
  EXPECT_LT(h, l);
  EXPECT_LT(h, 0.25);
}

TEST_F(RealRecordings, OtherPeopleArePredictedBetterWithTheirOwnAmplitudeScales) {
  // Leave one recording (person) out. Adapted: each test person's amplitude scales come from the
  // other half of their recording (amplitudes only); unadapted: the training people's.
  const auto both = testing::evaluatePlainAndAdapted(tracks_, "recording");
  ASSERT_TRUE(both);
  const auto& p = both->plain;
  const auto& a = both->adapted;
  const double hp = p["hammerstein"]["rms_error"], ha = a["hammerstein"]["rms_error"];
  std::printf("leave-one-out hammerstein: %.4f unadapted, %.4f adapted; arx %.4f smoothstep %.4f "
              "linear %.4f\n",
              hp, ha, a["arx"]["rms_error"].get<double>(), a["smoothstep"]["rms_error"].get<double>(),
              a["linear_interp"]["rms_error"].get<double>());
  // Measured 0.195 unadapted, 0.189 adapted, smoothstep 0.191, linear 0.197. ARX (0.183) is not
  // beaten on these three recordings: lp_d18's laugh moves faster than the saturation predicts
  // even on its own scale; with franck as a fourth recording the adapted model is below ARX
  // (docs/dynamics.md), which this test does not trace (about 4 minutes of tracking).
  EXPECT_LT(ha, hp);
  EXPECT_LT(ha, a["smoothstep"]["rms_error"].get<double>());
  EXPECT_LT(ha, a["linear_interp"]["rms_error"].get<double>());
  EXPECT_EQ(a["arx"]["rms_error"].get<double>(), p["arx"]["rms_error"].get<double>());
}

TEST_F(RealRecordings, EvaluationReportsJitterFloorOracleAndAmplitudeBins) {
  EvalOptions o;
  o.split = "time";
  auto res = evaluateDynamics(tracks_, o);
  ASSERT_TRUE(res) << res.error().message;
  const auto& r = res->report;
  const double floor = r["jitter_floor"]["rms_error"], oracle = r["oracle_smoothstep"]["rms_error"];
  std::printf("jitter floor %.4f, smoothstep with each transition's own duration %.4f\n", floor,
              oracle);
  // The smoothed recording is closer to the raw one than any predictor; knowing each
  // transition's duration beats the median duration; every method is closer to the smoothed
  // recording than to the raw one (jitter is part of the raw error).
  EXPECT_GT(floor, 0.0);
  EXPECT_LT(floor, oracle);
  EXPECT_LT(oracle, r["smoothstep"]["rms_error"].get<double>());
  for (const char* m : {"hammerstein", "arx", "smoothstep", "linear_interp"}) {
    EXPECT_LT(r[m]["rms_error_vs_smoothed"].get<double>(), r[m]["rms_error"].get<double>()) << m;
    EXPECT_GT(r[m]["rms_error"].get<double>(), floor) << m;
  }
  int binned = 0;
  for (const auto& [name, bin] : r["amplitude_bins"]["bins"].items())
    binned += bin["n_test"].get<int>();
  EXPECT_EQ(binned, r["hammerstein"]["n_test"].get<int>());
  EXPECT_EQ(r["pooling"], "global");
  EXPECT_EQ(r["start"], "rest at the start value");
}

TEST_F(RealRecordings, TrainingFindsTransitionsAxesClustersAndLinearNoiseLaw) {
  auto p = trainDynamics(tracks_, {});
  ASSERT_TRUE(p) << p.error().message;
  EXPECT_GE(p->training["transitions"].get<int>(), 300);
  // Second axes go mainly to the mouth and the jaw contour, never to the eyes. (On these
  // laughing clips the head pitches a lot, which also gives the nose tip and a brow end one.)
  int two = 0, mouthOrJaw = 0;
  for (int m = 0; m < kMarkers; ++m) {
    int n = 0;
    for (const AxisDynamics& a : p->axes) n += a.marker == m;
    if (n != 2) continue;
    ++two;
    mouthOrJaw += m <= 16 || m >= 48;
    EXPECT_FALSE(m >= 36 && m <= 47) << "eye marker " << m << " got two axes";
  }
  EXPECT_GE(two, 4);
  EXPECT_GE(mouthOrJaw, 0.75 * two);
  EXPECT_GE(p->clusters.size(), 3u);
  EXPECT_LE(p->clusters.size(), 8u);
  // Figure 5.6: the recovered command noise grows with the command amplitude.
  EXPECT_TRUE(p->noiseFit.growsLinearly);
  EXPECT_GT(p->noiseFit.slope, 0.0);
  auto m = MotionModels::create(*p, 1);
  EXPECT_TRUE(m);
}

}  // namespace
}  // namespace mimic::avatar
