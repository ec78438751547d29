// The avatar stage's restructuring (issue 21: drives behind one interface, AvatarPose passed as
// a value, the rig built from an AvatarSpec) changed no behaviour: a replay of franck.webm's
// first 300 frames, with the person model of its first 600 (the calibration the other franck
// tests share), writes the same trace as before, field by field, in both drives.
//
// The expected traces (tests/fixtures/trace_before/franck300_<drive>.jsonl) were written by the
// mimic of commit c9b65c7, the last before the change, with exactly the commands below, and
// stripped of the fields that measure time (timings_us, times_us, latency_us: they differ run to
// run). Tolerances: the trace prints weights with 4 decimals, degrees and pixels with 2 or 3;
// AvatarPose now carries the head in degrees where it carried radians (the filter runs in the
// other unit), which can move a printed last digit: one unit of the last printed digit, twice
// for landmarks and appearance (their arithmetic did not change; the slack is for the
// rounding of a value that sits on a boundary). The fixtures were written on another CPU; on an
// AMD EPYC with AVX-512 (2026-12-25) the same commit (5a80def) differs from them, byte for byte
// the same as the current tree there, by up to 0.023 in appearance parameters, 0.0073 (relative)
// in head-pose degrees, 4e-4 in avatar weights and 2 fit iterations (one frame of 300):
// rounding in the libraries' CPU-specific code moves the calibration's texture PCA. The
// tolerances below hold those with some room and stay far below what a behaviour change of
// the avatar stage moves (a wrong drive or rig changes weights by tenths). Anything larger is a
// behaviour change.
// When a later change alters behaviour on purpose, rewrite the fixtures with
// tests/fixtures/trace_before/README's commands and say why in the commit.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "run_binary.h"

namespace mimic::app {
namespace {

std::vector<nlohmann::json> readTrace(const std::string& path) {
  std::vector<nlohmann::json> lines;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) lines.push_back(nlohmann::json::parse(line));
  return lines;
}

// Compares `got` with `want` recursively; numbers within `tolerance(path)`; reports the first
// few differences with their paths.
void compare(const nlohmann::json& want, const nlohmann::json& got, const std::string& path,
             std::vector<std::string>& diffs) {
  if (diffs.size() >= 10) return;
  if (want.is_number() && got.is_number()) {
    const double w = want.get<double>(), g = got.get<double>();
    double tol = 0;
    if (path.find("/avatar/weights") != std::string::npos) tol = 6e-4;
    else if (path.find("/avatar/head") != std::string::npos) tol = 0.0201;
    else if (path.find("/appearance/") != std::string::npos) tol = 0.04 * std::max(1.0, std::abs(w));
    else if (path.find("/pose/") != std::string::npos) tol = 0.015 * std::max(1.0, std::abs(w));
    else if (path.find("/fit/iterations") != std::string::npos) tol = 2;
    else if (want.is_number_float()) tol = 2e-3 * std::max(1.0, std::abs(w));
    if (std::abs(w - g) > tol)
      diffs.push_back(path + ": " + want.dump() + " before, " + got.dump() + " now");
    return;
  }
  if (want.type() != got.type()) {
    diffs.push_back(path + ": " + want.dump() + " before, " + got.dump() + " now");
    return;
  }
  if (want.is_object()) {
    for (const auto& [key, value] : want.items()) {
      if (!got.contains(key)) {
        diffs.push_back(path + "/" + key + ": missing now");
        continue;
      }
      compare(value, got.at(key), path + "/" + key, diffs);
    }
    for (const auto& [key, value] : got.items())
      if (!want.contains(key)) diffs.push_back(path + "/" + key + ": new field " + value.dump());
  } else if (want.is_array()) {
    if (want.size() != got.size()) {
      diffs.push_back(path + ": " + std::to_string(want.size()) + " values before, " +
                      std::to_string(got.size()) + " now");
      return;
    }
    for (size_t i = 0; i < want.size(); ++i)
      compare(want[i], got[i], path + "/" + std::to_string(i), diffs);
  } else if (want != got) {
    diffs.push_back(path + ": " + want.dump() + " before, " + got.dump() + " now");
  }
}

TEST(TraceUnchanged, FranckFirst300FramesInBothDrivesAsBeforeTheAvatarStage) {
  const std::string video = std::string(MIMIC_SOURCE_DIR) + "/recordings/franck.webm";
  ASSERT_TRUE(std::filesystem::exists(video)) << video << ": run scripts/setup";
  std::string err;
  const std::string model =
      mimic::testing::calibratedOnce(video + " --max-frames 600", "franck600", &err);
  ASSERT_FALSE(model.empty()) << err;
  for (const std::string drive : {"mimic", "retarget"}) {
    SCOPED_TRACE(drive);
    const std::vector<nlohmann::json> want = readTrace(std::string(MIMIC_SOURCE_DIR) +
                                                       "/tests/fixtures/trace_before/franck300_" +
                                                       drive + ".jsonl");
    ASSERT_EQ(want.size(), 300u);
    const std::string trace = mimic::testing::processTmp() + "/unchanged_" + drive + ".jsonl";
    const mimic::testing::RunResult r = mimic::testing::runMimic(
        "replay " + video + " --person " + model + " --headless --drive " + drive +
            " --max-frames 300 --trace " + trace,
        "unchanged_" + drive);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    std::vector<nlohmann::json> got = readTrace(trace);
    ASSERT_EQ(got.size(), want.size());
    std::vector<std::string> diffs;
    for (size_t i = 0; i < got.size(); ++i) {
      for (const char* timing : {"timings_us", "times_us", "latency_us"}) {
        EXPECT_TRUE(got[i].contains(timing)) << "line " << i;
        got[i].erase(timing);
      }
      compare(want[i], got[i], "line " + std::to_string(i), diffs);
    }
    EXPECT_TRUE(diffs.empty()) << [&] {
      std::string s;
      for (const std::string& d : diffs) s += d + "\n";
      return s;
    }();
  }
}

}  // namespace
}  // namespace mimic::app
