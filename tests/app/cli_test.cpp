// The `mimic` command as a user meets it: exit codes and the exact one-line errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/config.h"
#include "run_binary.h"

namespace mimic::testing {
namespace {

const std::string kShared = MIMIC_SHARED_DIR;
const std::string kTmp = MIMIC_TEST_TMP;

TEST(Cli, MissingCameraFailsNamingTheDevice) {
  RunResult r = runMimic("live --device /dev/video99 --headless", "live99");
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.err.find("mimic: error: /dev/video99: "), std::string::npos) << r.err;
}

TEST(Cli, MissingVideoIsNamed) {
  RunResult r = runMimic("replay /nonexistent/clip.mp4 --headless --out x.mp4", "missing");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_EQ(r.err, "mimic: error: /nonexistent/clip.mp4: no such file\n");
  EXPECT_FALSE(std::filesystem::exists(kTmp + "/x.mp4"));
}

TEST(Cli, ReadNeedsAPersonModelAndOneSource) {
  RunResult noPerson = runMimic("read x.mp4 --headless", "read_no_person");
  EXPECT_NE(noPerson.exitCode, 0);
  EXPECT_NE(noPerson.err.find("--person is required"), std::string::npos) << noPerson.err;
  RunResult noSource = runMimic("read --person m.model --headless", "read_no_source");
  EXPECT_EQ(noSource.exitCode, 2);
  EXPECT_NE(noSource.err.find("read: give either a video or --live"), std::string::npos)
      << noSource.err;
  RunResult badModel = runMimic("read " + kShared + "/recordings/single_face_smile.mp4 --person "
                                "/nonexistent/m.model --headless",
                                "read_bad");
  EXPECT_EQ(badModel.exitCode, 1);
  EXPECT_NE(badModel.err.find("/nonexistent/m.model: no such file"), std::string::npos)
      << badModel.err;
}

TEST(Cli, EveryModeHasHelp) {
  for (const char* mode : {"replay", "live", "config", "calibrate", "read", "record"}) {
    RunResult r = runMimic(std::string(mode) + " --help", std::string("help_") + mode);
    EXPECT_EQ(r.exitCode, 0) << mode << ": " << r.err;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << mode;
  }
}

TEST(Cli, ConfigPrintShowsEffectiveConfig) {
  const std::string path = kTmp + "/cli_config.toml";
  std::ofstream(path) << "[camera]\nfps = 15\ndevice = \"/dev/video3\"\n";
  RunResult r = runMimic("--config " + path + " config --print", "config_print");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  auto printed = core::parseConfig(r.out, "printed");
  ASSERT_TRUE(printed.has_value()) << printed.error().message << "\n" << r.out;
  EXPECT_EQ(printed->camera.fps, 15);
  EXPECT_EQ(printed->camera.device, "/dev/video3");
  EXPECT_EQ(printed->camera.width, core::Config{}.camera.width);
}

TEST(Cli, BrokenConfigIsRejectedWithFileKeyAndLine) {
  const std::string path = kTmp + "/cli_broken.toml";
  std::ofstream(path) << "[camera]\nwidth = 640\nfps = \"lots\"\n";
  RunResult r = runMimic("--config " + path + " config --print", "config_broken");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_EQ(r.err, "mimic: error: " + path +
                       ":3: camera.fps: expected an integer in [1, 240], got \"lots\"\n");
  EXPECT_EQ(r.out, "");
}

TEST(Cli, CtrlCStopsCleanlyAndKeepsWhatWasProcessed) {
  // Realtime pacing makes the 200 s clip last long enough to be interrupted: SIGINT is sent a
  // second after the trace's partial file first holds data (frames are being processed), not
  // after a fixed time (loading the models takes 1-3 s, far longer under the sanitizers); after
  // 120 s whatever it holds.
  const std::string trace = kTmp + "/interrupted.jsonl";
  const std::string wrapper = kTmp + "/interrupt_when_tracing.sh";
  std::ofstream(wrapper) << "\"$@\" & pid=$!\n"
                            "for i in $(seq 1200); do\n"
                            "  [ -s " << trace << ".partial ] && sleep 1 && break\n"
                            "  kill -0 $pid 2>/dev/null || break\n"
                            "  sleep 0.1\n"
                            "done\n"
                            "kill -INT $pid; wait $pid\n";
  RunResult r = runMimic("replay " + kShared + "/recordings/franck.webm --headless --pace realtime "
                         "--trace " + trace,
                         "interrupt", "bash " + wrapper + " ");
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.err.find("(stopped by user)"), std::string::npos) << r.err;
  std::ifstream in(trace);
  int lines = 0;
  for (std::string line; std::getline(in, line);) ++lines;
  EXPECT_GT(lines, 5);
  EXPECT_LT(lines, 4998);
  EXPECT_FALSE(std::filesystem::exists(trace + ".partial"));
}

TEST(Cli, WindowReplayRunsUnderADisplay) {
  if (!std::getenv("DISPLAY")) GTEST_SKIP() << "no DISPLAY (scripts/test runs under xvfb-run)";
  RunResult r = runMimic("replay " + kShared + "/recordings/lp_d18_mouth_laugh.mp4 --pace fast "
                         "--max-frames 5",
                         "window");
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.err.find("replay: 5 frames processed"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace mimic::testing
