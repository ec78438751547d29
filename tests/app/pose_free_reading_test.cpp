// Issue 10, "reading improves": with the 2.5D AAM's pose-free appearance the disk point follows
// the head pose less than with the pre-issue-10 reading (dlib's landmarks projected on a 2D
// AAM: `calibrate --tracker dlib`), while the Pexels clip's sad and joyful frames stay in
// different sectors. The clip (looked at frame by frame): 0-227 crying, 228-249 the change,
// 250-471 smiling and laughing; the head drops while crying and lifts while laughing, so pose and
// expression go together across the classes: the pose dependence is measured within each class
// (R^2 of the disk point regressed on yaw and pitch), with the same poses (the AAM run's) for both.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "run_binary.h"

namespace mimic::testing {
namespace {

const std::string kVideo = std::string(MIMIC_SHARED_DIR) + "/recordings/pexels_langer_sad_to_joy.mp4";

struct Frame {
  int64_t seq;
  double x, y;
};

std::vector<nlohmann::json> readTrace(const std::string& path) {
  std::vector<nlohmann::json> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) out.push_back(nlohmann::json::parse(line));
  return out;
}

// R^2 of the disk point (x, y) regressed linearly on (yaw, pitch) over the frames in [from, to].
double poseR2(const std::vector<Frame>& frames, const std::map<int64_t, Eigen::Vector2d>& pose,
              int64_t from, int64_t to) {
  std::vector<const Frame*> sel;
  for (const Frame& f : frames)
    if (f.seq >= from && f.seq <= to && pose.count(f.seq)) sel.push_back(&f);
  const int n = static_cast<int>(sel.size());
  Eigen::MatrixXd x(n, 3), y(n, 2);
  for (int i = 0; i < n; ++i) {
    x.row(i) << pose.at(sel[i]->seq).x(), pose.at(sel[i]->seq).y(), 1.0;
    y.row(i) << sel[i]->x, sel[i]->y;
  }
  const Eigen::MatrixXd coef = x.colPivHouseholderQr().solve(y);
  const double residual = (y - x * coef).squaredNorm();
  const double total = (y.rowwise() - y.colwise().mean()).squaredNorm();
  return 1.0 - residual / total;
}

double sectorGapDeg(const std::vector<Frame>& frames) {
  double s[2] = {0, 0}, c[2] = {0, 0};
  for (const Frame& f : frames) {
    if (std::hypot(f.x, f.y) < 0.05) continue;
    const int k = f.seq < 228 ? 0 : (f.seq >= 250 ? 1 : -1);
    if (k < 0) continue;
    const double a = std::atan2(f.y, f.x);
    s[k] += std::sin(a);
    c[k] += std::cos(a);
  }
  const double d = std::atan2(s[0], c[0]) - std::atan2(s[1], c[1]);
  return std::abs(std::remainder(d, 2 * M_PI)) * 180 / M_PI;
}

TEST(PoseFreeReading, FollowsTheHeadPoseLessThanTheDlibProjectionAndKeepsSadFromJoy) {
  const std::string tmp = processTmp();
  std::vector<Frame> frames[2];
  std::map<int64_t, Eigen::Vector2d> pose;
  for (int k = 0; k < 2; ++k) {
    const std::string name = k == 0 ? "posefree_aam" : "posefree_dlib";
    const std::string model = tmp + "/" + name + ".model", trace = tmp + "/" + name + ".jsonl";
    RunResult cal = runMimic("calibrate " + kVideo + (k == 1 ? " --tracker dlib" : "") +
                                 " --no-dynamics --out " + model,
                             name + "_cal");
    ASSERT_EQ(cal.exitCode, 0) << cal.err;
    RunResult read = runMimic("read " + kVideo + " --person " + model + " --headless --trace " + trace,
                              name + "_read");
    ASSERT_EQ(read.exitCode, 0) << read.err;
    for (const nlohmann::json& t : readTrace(trace)) {
      if (t["status"] != "ok" || t["manifold"].is_null()) continue;
      ASSERT_EQ(t["fit"]["source"], k == 0 ? "aam" : "dlib");
      frames[k].push_back({t["seq"].get<int64_t>(), t["manifold"]["point"][0].get<double>(),
                           t["manifold"]["point"][1].get<double>()});
      if (k == 0)
        pose[t["seq"].get<int64_t>()] = {t["pose"]["yaw"].get<double>(), t["pose"]["pitch"].get<double>()};
    }
    ASSERT_GT(frames[k].size(), 400u);
  }
  double within[2];
  for (int k = 0; k < 2; ++k) {
    const double sad = poseR2(frames[k], pose, 0, 227), joy = poseR2(frames[k], pose, 250, 471);
    within[k] = 0.5 * (sad + joy);
    std::printf("%s: R^2 of the disk point on yaw, pitch: sad %.3f, joyful %.3f, all %.3f; sad and "
                "joyful sector centres %.0f degrees apart\n",
                k == 0 ? "2.5D AAM, pose-free" : "dlib landmarks, 2D AAM", sad, joy,
                poseR2(frames[k], pose, 0, 471), sectorGapDeg(frames[k]));
  }
  // Measured: mean R^2 0.49 pose-free against 0.74 for the dlib projection (sad 0.33 / 0.77,
  // joyful 0.65 / 0.71), a ratio of 0.67. The bar, a ratio below 0.85, leaves a margin of 0.18;
  // "less" alone (ratio < 1) would pass a pose-free reading that had lost most of its advantage.
  EXPECT_LT(within[0], 0.85 * within[1]) << "the pose-free reading follows the head pose less";
  EXPECT_GT(sectorGapDeg(frames[0]), 90.0);  // measured 170 degrees
}

}  // namespace
}  // namespace mimic::testing
