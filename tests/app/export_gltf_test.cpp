// `mimic export-gltf` end to end (issue 25 item 3): a headless replay of franck.webm's first 100
// frames writes a trace with the avatar's weights; export-gltf turns it into a .glb that
//   * the Khronos glTF Validator (npm gltf-validator, tests/tools/gltf_validate.js) reports with
//     no errors, and
//   * Blender's glTF importer (tests/tools/blender_import_gltf.py, headless) imports as ONE
//     glTF animation whose shape-key values at frame 71 are the trace's weights at that time
//     (the importer keys glTF time t at frame t * scene fps; the trace is interpolated linearly
//     between its frames there, as the LINEAR samplers are).
// Both skip, naming what is missing, only when the tool is absent (scripts/setup installs them).
// Plus the command's errors on bad input, and its notes on repeated times and a torn line.
#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "avatar/model/arkit_names.h"
#include "run_binary.h"

namespace {

namespace fs = std::filesystem;
using mimic::testing::processTmp;
using mimic::testing::readFile;
using mimic::testing::runMimic;

struct Exported {
  std::string trace, glb, err;
};

// Replays franck.webm (100 frames, headless) and exports its trace; once per test process.
const Exported& franckExport() {
  static const Exported e = [] {
    Exported out;
    out.trace = processTmp() + "/franck100.jsonl";
    out.glb = processTmp() + "/franck100.glb";
    const std::string video = std::string(MIMIC_SOURCE_DIR) + "/recordings/franck.webm";
    auto r = runMimic("replay " + video + " --headless --max-frames 100 --trace " + out.trace,
                      "gltf_replay");
    if (r.exitCode != 0) {
      out.err = "replay failed: " + r.err;
      return out;
    }
    r = runMimic("export-gltf " + out.trace + " --out " + out.glb, "gltf_export");
    if (r.exitCode != 0) out.err = "export-gltf failed: " + r.err;
    std::printf("%s", r.out.c_str());
    return out;
  }();
  return e;
}

bool onPath(const std::string& tool) {
  return std::system(("command -v " + tool + " >/dev/null 2>&1").c_str()) == 0;
}

// The last line of `text` starting with `prefix`, without it.
std::string lineAfter(const std::string& text, const std::string& prefix) {
  std::istringstream in(text);
  std::string found;
  for (std::string line; std::getline(in, line);)
    if (line.rfind(prefix, 0) == 0) found = line.substr(prefix.size());
  return found;
}

TEST(ExportGltf, FranckExportPassesTheKhronosValidator) {
  const std::string validator =
      std::string(MIMIC_SOURCE_DIR) + "/.cache/npm/node_modules/gltf-validator/package.json";
  if (!onPath("node")) GTEST_SKIP() << "node is not installed (scripts/setup installs nodejs)";
  if (!fs::exists(validator))
    GTEST_SKIP() << "npm gltf-validator is not in .cache/npm (scripts/setup installs it)";
  const Exported& e = franckExport();
  ASSERT_TRUE(e.err.empty()) << e.err;
  const std::string report = processTmp() + "/franck100_validator.json";
  const int rc = std::system(("node " + std::string(MIMIC_SOURCE_DIR) +
                              "/tests/tools/gltf_validate.js " + e.glb + " >" + report)
                                 .c_str());
  ASSERT_EQ(rc, 0) << "gltf_validate.js failed";
  const nlohmann::json j = nlohmann::json::parse(readFile(report));
  const auto& issues = j.at("issues");
  std::printf("validator: %d errors, %d warnings, %d infos, %d hints\n",
              issues.at("numErrors").get<int>(), issues.at("numWarnings").get<int>(),
              issues.at("numInfos").get<int>(), issues.at("numHints").get<int>());
  for (const auto& m : issues.at("messages"))
    if (m.at("severity").get<int>() == 0) ADD_FAILURE() << m.dump();
  EXPECT_EQ(issues.at("numErrors").get<int>(), 0);
  EXPECT_EQ(j.at("info").at("animationCount").get<int>(), 1);
}

struct TraceSeries {
  std::vector<double> t;  // seconds from the first frame
  std::vector<nlohmann::json> weights;
  std::vector<std::array<double, 3>> head;  // yaw, pitch, roll (degrees)
};

using Quat = std::array<double, 4>;  // w x y z
Quat mul(const Quat& a, const Quat& b) {
  return {a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
          a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
          a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
          a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]};
}
// The renderer's head rotation Ry(yaw) Rx(pitch) Rz(roll) in glTF axes (+Y up, face +Z).
Quat headQuat(const std::array<double, 3>& ypr) {
  const double h = M_PI / 360.0;  // half an angle, per degree
  return mul(mul(Quat{std::cos(ypr[0] * h), 0, std::sin(ypr[0] * h), 0},
                 Quat{std::cos(ypr[1] * h), std::sin(ypr[1] * h), 0, 0}),
             Quat{std::cos(ypr[2] * h), 0, 0, std::sin(ypr[2] * h)});
}

TraceSeries readSeries(const std::string& path) {
  TraceSeries s;
  std::ifstream in(path);
  int64_t t0 = 0;
  for (std::string line; std::getline(in, line);) {
    const auto j = nlohmann::json::parse(line);
    const int64_t ts = j.at("ts_us").get<int64_t>();
    if (s.t.empty()) t0 = ts;
    s.t.push_back((ts - t0) * 1e-6);
    s.weights.push_back(j.at("avatar").at("weights"));
    const auto& h = j.at("avatar").at("head");
    s.head.push_back(
        {h.at("yaw").get<double>(), h.at("pitch").get<double>(), h.at("roll").get<double>()});
  }
  return s;
}

TEST(ExportGltf, BlenderImportsOneAnimationWithTheTraceWeightsAtFrame71) {
  if (!onPath("blender")) GTEST_SKIP() << "blender is not installed (scripts/setup installs it)";
  const Exported& e = franckExport();
  ASSERT_TRUE(e.err.empty()) << e.err;
  constexpr int kFrame = 71;
  const std::string log = processTmp() + "/franck100_blender.log";
  const auto start = std::chrono::steady_clock::now();
  const int rc =
      std::system(("blender -b --factory-startup --python " + std::string(MIMIC_SOURCE_DIR) +
                   "/tests/tools/blender_import_gltf.py -- " + e.glb + " " +
                   std::to_string(kFrame) + " >" + log + " 2>&1")
                      .c_str());
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("blender import took %.1f s\n", seconds);
  const std::string text = readFile(log);
  ASSERT_EQ(rc, 0) << text;
  const std::string json = lineAfter(text, "MIMIC_JSON ");
  ASSERT_FALSE(json.empty()) << text;
  const nlohmann::json b = nlohmann::json::parse(json);

  // One glTF animation: every action Blender made (one per animated ID: the object's rotation,
  // the mesh's shape keys) is stashed in an NLA track named after that one animation.
  std::set<std::string> tracks;
  for (const auto& [id, names] : b.at("nla_tracks").items())
    for (const auto& n : names) tracks.insert(n.get<std::string>());
  EXPECT_EQ(tracks, std::set<std::string>{"mimic"}) << b.at("nla_tracks").dump();
  EXPECT_FALSE(b.at("actions").empty());
  for (const auto& a : b.at("actions")) EXPECT_EQ(a.get<std::string>().rfind("mimic", 0), 0u) << a;
  std::printf("blender actions: %s\n", b.at("actions").dump().c_str());

  // The trace at frame 71's time, interpolated linearly between its frames.
  const double t = kFrame / b.at("fps").get<double>();
  const TraceSeries s = readSeries(e.trace);
  ASSERT_GT(s.t.size(), 2u);
  ASSERT_LT(t, s.t.back()) << "frame 71 is past the animation's end";
  size_t i = 0;
  while (i + 2 < s.t.size() && s.t[i + 1] <= t) ++i;
  const double a = (t - s.t[i]) / (s.t[i + 1] - s.t[i]);
  ASSERT_TRUE(b.at("shape_keys").contains("Head")) << b.at("shape_keys").dump();
  const auto& keys = b.at("shape_keys").at("Head");
  EXPECT_EQ(keys.size(), mimic::avatar::kArkitNames.size());
  constexpr double kTolerance = 1e-5;  // float storage and Blender's float F-curves (seen: 6e-8)
  double largest = 0;
  int compared = 0;
  for (const auto& [name, value] : s.weights[i].items()) {
    if (!keys.contains(name)) continue;
    const double want = (1 - a) * value.get<double>() + a * s.weights[i + 1].at(name).get<double>();
    EXPECT_NEAR(keys.at(name).get<double>(), want, kTolerance) << name;
    largest = std::max(largest, want);
    ++compared;
  }
  EXPECT_EQ(compared, 52);
  EXPECT_GT(largest, 0.05) << "the face does nothing at frame 71: the comparison says little";

  // The head: Blender keys each quaternion component and interpolates them linearly; its
  // importer turns glTF's +Y up into +Z up, (w, x, y, z) -> (w, x, -z, y).
  Quat q0 = headQuat(s.head[i]), q1 = headQuat(s.head[i + 1]), q;
  double n = 0;
  for (int k = 0; k < 4; ++k) n += (q[k] = (1 - a) * q0[k] + a * q1[k]) * q[k];
  for (auto& c : q) c /= std::sqrt(n);
  const Quat want{q[0], q[1], -q[3], q[2]};
  const auto& got = b.at("rotations").at("Head");
  double dot = 0;
  for (int k = 0; k < 4; ++k) dot += want[k] * got.at(k).get<double>();
  const double angleDeg = 2 * std::acos(std::min(1.0, std::abs(dot))) * 180 / M_PI;
  EXPECT_LT(angleDeg, 0.05) << "Blender's head rotation differs from the trace's by " << angleDeg
                            << " degrees: " << got.dump();
  const double turnDeg = 2 * std::acos(std::min(1.0, std::abs(q[0]))) * 180 / M_PI;
  std::printf("head at frame %d: turned %.2f degrees; Blender within %.4f degrees\n", kFrame,
              turnDeg, angleDeg);
}

// A short synthetic trace of the generated head's channels.
std::string syntheticTrace(const std::string& name, const std::vector<int64_t>& times,
                           bool avatar = true, const std::string& tail = "") {
  const std::string path = processTmp() + "/" + name;
  std::ofstream out(path);
  for (size_t f = 0; f < times.size(); ++f) {
    nlohmann::json j{{"seq", f}, {"ts_us", times[f]}, {"status", "ok"}};
    if (avatar) {
      nlohmann::json w = nlohmann::json::object();
      for (auto n : mimic::avatar::kArkitNames) w[std::string(n)] = 0.1 * f;
      j["avatar"] = {{"drive", "landmarks"},
                     {"weights", w},
                     {"head", {{"yaw", 5.0 * f}, {"pitch", 0.0}, {"roll", 0.0}}}};
    }
    out << j.dump() << "\n";
  }
  out << tail;
  return path;
}

TEST(ExportGltf, BadInputIsAnErrorNamingTheFile) {
  const std::string out = processTmp() + "/bad.glb";
  const std::string noAvatar = syntheticTrace("no_avatar.jsonl", {0, 33'333}, false);
  auto r = runMimic("export-gltf " + noAvatar + " --out " + out, "gltf_no_avatar");
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.err.find(noAvatar + ": line 1: no avatar weights: replay with an avatar"),
            std::string::npos)
      << r.err;

  const std::string notJson = syntheticTrace("not_json.jsonl", {0}, true, "{oops\n");
  r = runMimic("export-gltf " + notJson + " --out " + out, "gltf_not_json");
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.err.find(notJson + ": line 2: not JSON"), std::string::npos) << r.err;

  const std::string good = syntheticTrace("good.jsonl", {0, 33'333, 66'666});
  const std::string badAvatar = processTmp() + "/bad_avatar.glb";
  std::ofstream(badAvatar) << "glTF????";
  r = runMimic("export-gltf " + good + " --avatar " + badAvatar + " --out " + out,
               "gltf_bad_avatar");
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.err.find(badAvatar + ": not a loadable glTF file"), std::string::npos) << r.err;

  r = runMimic("export-gltf " + good + " --out /nonexistent-dir/a.glb", "gltf_unwritable");
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.err.find("/nonexistent-dir/a.glb: cannot write"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST(ExportGltf, ASessionFolderWithRepeatedTimesAndATornLineExportsWithNotes) {
  const std::string session = processTmp() + "/gltf_session";
  fs::create_directories(session);
  const std::string trace = syntheticTrace("trace_src.jsonl", {100, 33'433, 33'433, 66'766}, true,
                                           "{\"seq\":4,\"ts_us\":99");
  fs::rename(trace, session + "/trace.jsonl");
  const std::string out = processTmp() + "/session.glb";
  const auto r = runMimic("export-gltf " + session + " --out " + out, "gltf_session");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("3 keys"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1 line(s) dropped"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("torn last line"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("52 by name"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(out));
}

}  // namespace
