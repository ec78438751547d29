#include "core/config.h"

#include <gtest/gtest.h>

#include <fstream>

namespace mimic::core {
namespace {

std::string errorOf(const std::string& text) {
  auto result = parseConfig(text, "mimic.toml");
  EXPECT_FALSE(result.has_value()) << "expected an error for:\n" << text;
  return result ? std::string() : result.error().message;
}

TEST(Config, EmptyFileGivesDefaults) {
  auto config = parseConfig("", "mimic.toml");
  ASSERT_TRUE(config.has_value());
  EXPECT_EQ(config->camera.device, "/dev/video0");
  EXPECT_EQ(config->camera.fps, 30);
  EXPECT_EQ(config->pipeline.pacing, "auto");
}

TEST(Config, ValuesOverrideDefaults) {
  auto config = parseConfig(
      "[camera]\ndevice = \"/dev/video2\"\nwidth = 1280\nformat = \"mjpeg\"\n"
      "[tracker]\nredetect_interval = 3\n",
      "mimic.toml");
  ASSERT_TRUE(config.has_value()) << config.error().message;
  EXPECT_EQ(config->camera.device, "/dev/video2");
  EXPECT_EQ(config->camera.width, 1280);
  EXPECT_EQ(config->camera.height, 480);
  EXPECT_EQ(config->camera.format, "mjpeg");
  EXPECT_EQ(config->tracker.redetectInterval, 3);
}

TEST(Config, WrongTypeNamesFileLineAndKey) {
  EXPECT_EQ(errorOf("[camera]\n\nfps = \"fast\"\n"),
            "mimic.toml:3: camera.fps: expected an integer in [1, 240], got \"fast\"");
}

TEST(Config, OutOfRangeNamesTheRange) {
  EXPECT_EQ(errorOf("[camera]\nfps = 1000\n"),
            "mimic.toml:2: camera.fps: expected an integer in [1, 240], got 1000");
}

// Found by fuzz/fuzz_config: a float too large for an integer was converted before the type
// check (undefined behaviour, a UBSan report); it is now a plain type error. The conversion
// itself is only seen by clang's UBSan (gcc's -fsanitize=undefined leaves float-cast-overflow
// out): the crashing input is also in fuzz/corpus/fuzz_config/, which every fuzz run replays.
TEST(Config, HugeFloatForAnIntegerKeyIsATypeError) {
  const std::string prefix = "mimic.toml:2: camera.width: expected an integer in [16, 8192], got ";
  for (const char* value : {"6.45556e+52", "-1e300", "640.0", "inf", "nan"}) {
    const std::string error = errorOf(std::string("[camera]\nwidth = ") + value + "\n");
    EXPECT_EQ(error.substr(0, prefix.size()), prefix) << value;
  }
}

TEST(Config, EnumValueListsTheChoices) {
  EXPECT_EQ(errorOf("[camera]\nformat = \"h264\"\n"),
            "mimic.toml:2: camera.format: expected one of \"auto\", \"yuyv\", \"mjpeg\", got "
            "\"h264\"");
}

TEST(Config, UnknownKeyAndSectionAreRejected) {
  EXPECT_EQ(errorOf("[camera]\nfsp = 30\n"), "mimic.toml:2: camera.fsp: unknown key");
  EXPECT_EQ(errorOf("[kamera]\nfps = 30\n"), "mimic.toml:1: kamera: unknown section");
}

TEST(Config, SectionMustBeATable) {
  EXPECT_EQ(errorOf("camera = 3\n"), "mimic.toml:1: camera: expected a table, got 3");
}

TEST(Config, SyntaxErrorGivesLine) {
  const std::string message = errorOf("[camera]\nfps = = 3\n");
  EXPECT_EQ(message.rfind("mimic.toml:2: syntax error: ", 0), 0u) << message;
}

TEST(Config, MissingFileIsNamed) {
  auto result = loadConfig("/nonexistent/mimic.toml");
  ASSERT_FALSE(result.has_value());
  EXPECT_EQ(result.error().message, "/nonexistent/mimic.toml: cannot open config file");
}

TEST(Config, PrintedConfigParsesBackToTheSameValues) {
  Config config;
  config.camera.device = "/dev/video7";
  config.camera.fps = 15;
  config.pipeline.pacing = "realtime";
  config.tracker.minFacePx = 64;
  auto reparsed = parseConfig(toToml(config), "printed");
  ASSERT_TRUE(reparsed.has_value()) << reparsed.error().message;
  EXPECT_EQ(reparsed->camera.device, "/dev/video7");
  EXPECT_EQ(reparsed->camera.fps, 15);
  EXPECT_EQ(reparsed->pipeline.pacing, "realtime");
  EXPECT_EQ(reparsed->tracker.minFacePx, 64);
  EXPECT_EQ(toToml(*reparsed), toToml(config));
}

TEST(Config, ShippedConfigFileIsValid) {
  auto config = loadConfig(std::string(MIMIC_SOURCE_DIR) + "/config/mimic.toml");
  ASSERT_TRUE(config.has_value()) << config.error().message;
  EXPECT_EQ(toToml(*config), toToml(Config{})) << "config/mimic.toml should show the defaults";
}

}  // namespace
}  // namespace mimic::core
