// --export-csv (app/outputs/csv_sink.h): the Live Link Face layout column for column, timecodes
// that read back to the frames' timestamps, rows that are the trace's avatar weights, and a
// file whole up to its last row when the run is killed.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "app/outputs/arkit_frame.h"
#include "app/outputs/csv_sink.h"
#include "avatar/model/arkit_names.h"
#include "run_binary.h"

namespace mimic::app {
namespace {

// Live Link Face's header as the app writes it (Epic's Live Link Face for iOS, "Export CSV";
// the same line is quoted by the importers that read its takes). Typed out here, not built from
// kLiveLinkFaceColumns, so a wrong order or spelling in the sink fails.
constexpr const char* kLiveLinkFaceHeader =
    "Timecode,BlendShapeCount,EyeBlinkLeft,EyeLookDownLeft,EyeLookInLeft,EyeLookOutLeft,"
    "EyeLookUpLeft,EyeSquintLeft,EyeWideLeft,EyeBlinkRight,EyeLookDownRight,EyeLookInRight,"
    "EyeLookOutRight,EyeLookUpRight,EyeSquintRight,EyeWideRight,JawForward,JawRight,JawLeft,"
    "JawOpen,MouthClose,MouthFunnel,MouthPucker,MouthRight,MouthLeft,MouthSmileLeft,"
    "MouthSmileRight,MouthFrownLeft,MouthFrownRight,MouthDimpleLeft,MouthDimpleRight,"
    "MouthStretchLeft,MouthStretchRight,MouthRollLower,MouthRollUpper,MouthShrugLower,"
    "MouthShrugUpper,MouthPressLeft,MouthPressRight,MouthLowerDownLeft,MouthLowerDownRight,"
    "MouthUpperUpLeft,MouthUpperUpRight,BrowDownLeft,BrowDownRight,BrowInnerUp,BrowOuterUpLeft,"
    "BrowOuterUpRight,CheekPuff,CheekSquintLeft,CheekSquintRight,NoseSneerLeft,NoseSneerRight,"
    "TongueOut,HeadYaw,HeadPitch,HeadRoll,LeftEyeYaw,LeftEyePitch,LeftEyeRoll,RightEyeYaw,"
    "RightEyePitch,RightEyeRoll";

std::vector<std::string> split(const std::string& line, char sep = ',') {
  std::vector<std::string> out;
  std::stringstream s(line);
  for (std::string field; std::getline(s, field, sep);) out.push_back(field);
  if (!line.empty() && line.back() == sep) out.emplace_back();
  return out;
}

std::string video() { return std::string(MIMIC_SOURCE_DIR) + "/recordings/franck.webm"; }

TEST(LiveLinkFaceCsv, HeaderIsLiveLinkFacesLayout) {
  EXPECT_EQ(liveLinkFaceHeader(), kLiveLinkFaceHeader);
  // Every blendshape column is one ARKit blendshape, each of the 52 exactly once.
  std::vector<int> seen(avatar::kArkitNames.size(), 0);
  for (std::string_view column : kLiveLinkFaceColumns) {
    const auto arkit = avatar::canonicalArkitName(column);
    ASSERT_TRUE(arkit.has_value()) << column;
    for (size_t k = 0; k < avatar::kArkitNames.size(); ++k)
      if (avatar::kArkitNames[k] == *arkit) ++seen[k];
  }
  for (size_t k = 0; k < seen.size(); ++k) EXPECT_EQ(seen[k], 1) << avatar::kArkitNames[k];
}

TEST(LiveLinkFaceCsv, TimecodesAreFramesAt60fpsAndReadBack) {
  // Worked by hand: 1.5 s is second 1, frame 30 of 60; 1 h 2 min 3.0125 s is frame 0.75.
  EXPECT_EQ(liveLinkFaceTimecode(1'500'000), "00:00:01:30.000");
  EXPECT_EQ(liveLinkFaceTimecode(3'723'012'500), "01:02:03:00.750");
  EXPECT_EQ(liveLinkFaceTimecode(40'000), "00:00:00:02.400");  // 25 fps frame 1 = 2.4 frames
  for (int64_t us : {int64_t{0}, int64_t{40'000}, int64_t{1'234'567}, int64_t{86'399'999'999}}) {
    const auto back = parseLiveLinkFaceTimecode(liveLinkFaceTimecode(us));
    ASSERT_TRUE(back.has_value()) << us;
    // A thousandth of a 60 fps frame is 16.7 us: the timecode keeps the time to within 9 us.
    EXPECT_NEAR(static_cast<double>(*back), static_cast<double>(us), 9.0) << us;
  }
  EXPECT_FALSE(parseLiveLinkFaceTimecode("00:00:01:60.000"));  // no frame 60 at 60 fps
  EXPECT_FALSE(parseLiveLinkFaceTimecode("00:61:01:00.000"));
  EXPECT_FALSE(parseLiveLinkFaceTimecode("00:00:01:00.000x"));
  EXPECT_FALSE(parseLiveLinkFaceTimecode("garbage"));
}

TEST(LiveLinkFaceCsv, SinkWritesThePosesArkitWeightsAndHead) {
  const std::string path = mimic::testing::processTmp() + "/sink.csv";
  auto sink = CsvSink::open(path);
  ASSERT_TRUE(sink) << sink.error().message;
  // An avatar whose channels are in its own order, two of them ARKit, one not.
  std::vector<avatar::MorphChannel> channels = {
      {"Smile_R", "mouthSmileRight"}, {"horns", ""}, {"JAW_OPEN", "jawOpen"}};
  ArkitFrame arkit(channels);
  EXPECT_EQ(arkit.missing().size(), 50u);
  avatar::AvatarPose pose;
  pose.weights = {0.25f, 0.9f, 0.5f};
  pose.head = {30.f, -10.f, 5.f};
  SinkFrame frame;
  frame.timestampUs = 2'000'000;
  frame.pose = &pose;
  frame.arkit = arkit.fill(pose);
  ASSERT_TRUE((*sink)->write(frame));
  ASSERT_TRUE((*sink)->finish());
  std::ifstream in(path);
  std::string header, row, extra;
  std::getline(in, header);
  std::getline(in, row);
  EXPECT_FALSE(std::getline(in, extra));
  const std::vector<std::string> names = split(header), values = split(row);
  ASSERT_EQ(values.size(), names.size());
  ASSERT_EQ(values.size(), 63u);
  EXPECT_EQ(values[0], "00:00:02:00.000");
  EXPECT_EQ(values[1], "61");
  for (size_t c = 2; c < names.size(); ++c) {
    const double v = std::stod(values[c]);
    if (names[c] == "MouthSmileRight") EXPECT_DOUBLE_EQ(v, 0.25);
    else if (names[c] == "JawOpen") EXPECT_DOUBLE_EQ(v, 0.5);
    else if (names[c] == "HeadYaw") EXPECT_NEAR(v, 30 * M_PI / 180, 1e-6);
    else if (names[c] == "HeadPitch") EXPECT_NEAR(v, -10 * M_PI / 180, 1e-6);
    else if (names[c] == "HeadRoll") EXPECT_NEAR(v, 5 * M_PI / 180, 1e-6);
    else EXPECT_EQ(v, 0.0) << names[c];
  }
}

TEST(LiveLinkFaceCsv, UnwritablePathIsNamed) {
  auto sink = CsvSink::open("/nonexistent-dir/x.csv");
  ASSERT_FALSE(sink);
  EXPECT_NE(sink.error().message.find("--export-csv"), std::string::npos);
  EXPECT_NE(sink.error().message.find("/nonexistent-dir/x.csv"), std::string::npos);
}

// The replay's CSV read back gives the trace's avatar weights and head, row for row.
TEST(LiveLinkFaceCsv, ReplayRowsAreTheTracesAvatarWeights) {
  const std::string dir = mimic::testing::processTmp();
  const std::string csv = dir + "/franck.csv", trace = dir + "/franck_csv.jsonl";
  const auto r = mimic::testing::runMimic("replay " + video() + " --headless --max-frames 120 --trace " +
                                              trace + " --export-csv " + csv,
                                          "csv_replay");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  std::ifstream in(csv), tin(trace);
  std::string header;
  ASSERT_TRUE(std::getline(in, header));
  EXPECT_EQ(header, kLiveLinkFaceHeader);
  const std::vector<std::string> names = split(header);
  int rows = 0, moving = 0;
  int64_t firstUs = -1;
  for (std::string row, line; std::getline(in, row) && std::getline(tin, line); ++rows) {
    const auto t = nlohmann::json::parse(line);
    const std::vector<std::string> values = split(row);
    ASSERT_EQ(values.size(), 63u) << "row " << rows;
    const auto back = parseLiveLinkFaceTimecode(values[0]);
    ASSERT_TRUE(back) << values[0];
    const int64_t ts = t["times_us"]["capture"].get<int64_t>();
    if (firstUs < 0) firstUs = ts;
    EXPECT_NEAR(static_cast<double>(*back), static_cast<double>(ts), 9.0) << "row " << rows;
    const auto& weights = t["avatar"]["weights"];  // the default head: ARKit-named channels
    for (size_t c = 2; c < 54; ++c) {
      const std::string arkit = *avatar::canonicalArkitName(names[c]);
      ASSERT_TRUE(weights.contains(arkit)) << arkit;
      // The trace prints 4 decimals, the CSV 6.
      EXPECT_NEAR(std::stod(values[c]), weights[arkit].get<double>(), 5.1e-5)
          << names[c] << " row " << rows;
    }
    const auto& head = t["avatar"]["head"];
    EXPECT_NEAR(std::stod(values[54]), head["yaw"].get<double>() * M_PI / 180, 2e-4);
    EXPECT_NEAR(std::stod(values[55]), head["pitch"].get<double>() * M_PI / 180, 2e-4);
    EXPECT_NEAR(std::stod(values[56]), head["roll"].get<double>() * M_PI / 180, 2e-4);
    if (std::stod(values[2 + 17]) > 0.05) ++moving;  // JawOpen: franck talks
  }
  EXPECT_EQ(rows, 120);
  EXPECT_GT(moving, 5) << "the jaw never opened: the CSV carries no motion";
  std::string more;
  EXPECT_FALSE(std::getline(in, more)) << "more CSV rows than trace lines";
}

// A run killed with SIGKILL mid-export leaves the header and whole rows only. The kill comes
// once the file has 20 rows (polled), so it lands mid-run however slow the start-up is.
TEST(LiveLinkFaceCsv, KilledRunLeavesWholeRows) {
  const std::string csv = mimic::testing::processTmp() + "/killed.csv";
  std::filesystem::remove(csv);
  const std::string args = std::string("exec ") + MIMIC_BINARY + " replay " + video() +
                           " --headless --pace realtime --export-csv " + csv +
                           " >/dev/null 2>&1 </dev/null";
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::execl("/bin/sh", "sh", "-c", args.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  auto lines = [&] {
    const std::string text = mimic::testing::readFile(csv);
    return std::count(text.begin(), text.end(), '\n');
  };
  bool exited = false;
  for (int i = 0; i < 2400 && lines() < 21; ++i) {  // up to 120 s
    if (::waitpid(child, nullptr, WNOHANG) == child) {
      exited = true;
      break;
    }
    ::usleep(50'000);
  }
  ASSERT_FALSE(exited) << "the replay ended before it was killed";
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
  const std::string text = mimic::testing::readFile(csv);
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n') << "torn last row";
  std::stringstream s(text);
  std::string header;
  std::getline(s, header);
  EXPECT_EQ(header, kLiveLinkFaceHeader);
  int rows = 0;
  for (std::string row; std::getline(s, row); ++rows) {
    const auto values = split(row);
    ASSERT_EQ(values.size(), 63u) << "row " << rows << ": " << row;
    EXPECT_TRUE(parseLiveLinkFaceTimecode(values[0])) << values[0];
    for (size_t c = 1; c < values.size(); ++c) {
      size_t used = 0;
      (void)std::stod(values[c], &used);
      EXPECT_EQ(used, values[c].size()) << "row " << rows << " column " << c;
    }
  }
  EXPECT_GE(rows, 20);
  EXPECT_LT(rows, 1500) << "the whole video was written: the kill came too late to test";
}

}  // namespace
}  // namespace mimic::app
