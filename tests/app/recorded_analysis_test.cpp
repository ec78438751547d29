// A session's recorded analysis (app/recorded_analysis.h): what TraceWriter wrote reads back
// as the same FaceFit; each malformed line is named; and `mimic replay <session> --analysis
// recorded` shows the recorded fits rather than tracking the frames again (a planted analysis
// that no tracker would produce comes out unchanged), skips the frames without one, and reads
// expressions from the recorded appearance.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "analysis/person_model/expression_reader.h"
#include "analysis/person_model/person_model.h"
#include "app/recorded_analysis.h"
#include "app/trace_writer.h"
#include "capture/session_writer.h"
#include "capture/video_file_source.h"
#include "core/atomic_file.h"
#include "run_binary.h"
#include "synthetic_person.h"

namespace mimic::app {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using mimic::testing::runMimic;

const std::string kVideo = std::string(MIMIC_SHARED_DIR) + "/recordings/single_face_smile.mp4";

analysis::FaceFit plantedFit(int64_t seq, int appearance) {
  analysis::FaceFit f;
  f.seq = seq;
  f.timestampUs = 1000 + 33333 * seq;
  f.status = analysis::FitStatus::kOk;
  f.source = analysis::FitSource::kAam;
  for (int i = 0; i < analysis::kNumLandmarks; ++i)  // quarter pixels: exact in the trace
    f.landmarksPx[i] = {10.25f + 4 * i + seq, 200.5f - 2 * i};
  f.headPose.yawDeg = 3.5f + seq;
  f.headPose.pitchDeg = -2.25f;
  f.headPose.rollDeg = 1.75f;
  f.appearance.resize(appearance);
  for (int i = 0; i < appearance; ++i) f.appearance(i) = 0.125f * (i + 1) - 0.5f;
  f.residual = 0.5f;
  f.iterations = 7;
  f.detectorRan = seq == 0;
  return f;
}

std::string writeText(const std::string& name, const std::string& text) {
  const std::string path = mimic::testing::processTmp() + "/" + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

TEST(RecordedAnalysis, ReadsBackWhatTheTraceWriterWrote) {
  const std::string path = mimic::testing::processTmp() + "/recorded_roundtrip.jsonl";
  {
    auto trace = TraceWriter::open(path);
    ASSERT_TRUE(trace) << trace.error().message;
    core::StageTimings timings;
    timings.set("track", 1234);
    // Out of order on purpose (find() must not depend on it), a lost and an unconverged frame.
    trace->write(plantedFit(4, 6), timings);
    trace->write(plantedFit(1, 6), timings);
    analysis::FaceFit lost;
    lost.seq = 2;
    lost.timestampUs = 77;
    lost.detectorRan = true;
    trace->write(lost, timings);
    analysis::FaceFit unconverged = plantedFit(3, 6);
    unconverged.status = analysis::FitStatus::kNotConverged;
    trace->write(unconverged, timings);
    ASSERT_TRUE(trace->finish().has_value());
  }
  auto rec = RecordedAnalysis::load(path);
  ASSERT_TRUE(rec) << rec.error().message;
  EXPECT_EQ(rec->size(), 4u);
  EXPECT_EQ(rec->okFrames(), 2);
  EXPECT_EQ(rec->appearanceSize(), 6);
  EXPECT_EQ(rec->find(0), nullptr);
  EXPECT_EQ(rec->find(5), nullptr);
  for (int64_t seq : {1, 4}) {
    const analysis::FaceFit want = plantedFit(seq, 6);
    const analysis::FaceFit* got = rec->find(seq);
    ASSERT_NE(got, nullptr) << seq;
    EXPECT_TRUE(got->ok());
    EXPECT_EQ(got->timestampUs, want.timestampUs);
    EXPECT_EQ(got->source, analysis::FitSource::kAam);
    for (int i = 0; i < analysis::kNumLandmarks; ++i) {
      EXPECT_EQ(got->landmarksPx[i].x(), want.landmarksPx[i].x()) << seq << " point " << i;
      EXPECT_EQ(got->landmarksPx[i].y(), want.landmarksPx[i].y()) << seq << " point " << i;
    }
    EXPECT_FLOAT_EQ(got->headPose.yawDeg, want.headPose.yawDeg);
    EXPECT_FLOAT_EQ(got->headPose.pitchDeg, -2.25f);
    EXPECT_FLOAT_EQ(got->headPose.rollDeg, 1.75f);
    ASSERT_EQ(got->appearance.size(), 6);
    for (int i = 0; i < 6; ++i) EXPECT_FLOAT_EQ(got->appearance(i), want.appearance(i));
    EXPECT_FLOAT_EQ(got->residual, 0.5f);
    EXPECT_EQ(got->iterations, 7);
  }
  const analysis::FaceFit* lost = rec->find(2);
  ASSERT_NE(lost, nullptr);
  EXPECT_EQ(lost->status, analysis::FitStatus::kLost);
  EXPECT_EQ(lost->timestampUs, 77);
  EXPECT_TRUE(lost->detectorRan);
  EXPECT_EQ(rec->find(3)->status, analysis::FitStatus::kNotConverged);
}

TEST(RecordedAnalysis, IgnoresATornLastLine) {
  const std::string path =
      writeText("recorded_torn.jsonl", "{\"seq\":0,\"ts_us\":5,\"status\":\"lost\"}\n{\"seq\":1,\"ts_");
  auto rec = RecordedAnalysis::load(path);
  ASSERT_TRUE(rec) << rec.error().message;
  EXPECT_EQ(rec->size(), 1u);
  EXPECT_EQ(rec->tornBytes(), 13);  // {"seq":1,"ts_
}

TEST(RecordedAnalysis, NamesTheFileLineAndFieldOfBadInput) {
  const std::string lost = R"({"seq":0,"ts_us":5,"status":"lost"})";
  std::string ok68 = R"({"seq":1,"ts_us":6,"status":"ok","pose":{"yaw":0,"pitch":0,"roll":0},"landmarks":[)";
  for (int i = 0; i < 68; ++i) ok68 += std::string(i ? "," : "") + "[1,2]";
  ok68 += "]";
  std::string ok68seq2 = ok68;
  ok68seq2.replace(ok68seq2.find("\"seq\":1"), 7, "\"seq\":2");
  const struct {
    const char* name;
    std::string text;
    std::string error;
  } cases[] = {
      {"json", lost + "\n{\"seq\":1,\n", "line 2: not valid JSON"},
      {"array", "[1,2]\n", "line 1: not a JSON object"},
      {"seq", R"({"ts_us":5,"status":"lost"})" "\n", "line 1: seq: missing or not an integer"},
      {"negative", R"({"seq":-3,"ts_us":5,"status":"lost"})" "\n", "line 1: seq: -3 is negative"},
      {"status", R"({"seq":0,"ts_us":5,"status":"fine"})" "\n",
       "line 1: status: \"fine\" is not ok, lost or not_converged"},
      {"source", R"({"seq":0,"ts_us":5,"status":"lost","fit":{"source":"x"}})" "\n",
       "line 1: fit.source: not \"aam\" or \"dlib\""},
      {"few", R"({"seq":0,"ts_us":5,"status":"ok","landmarks":[[1,2],[3,4],[5,6]]})" "\n",
       "line 1: landmarks: expected 68 [x, y] points, got 3"},
      {"point", ok68.substr(0, ok68.size() - 6) + "[1]]}\n",
       "line 1: landmarks: point 67 is not [x, y]"},
      {"pose", R"({"seq":0,"ts_us":5,"status":"ok","landmarks":[]})" "\n",
       "line 1: landmarks: expected 68 [x, y] points, got 0"},
      {"twice", lost + "\n" + lost + "\n", "line 2: seq 0 appears twice (first on line 1)"},
      {"appearance", ok68 + ",\"appearance\":[1,2]}\n" + ok68seq2 + ",\"appearance\":[1,2,3]}\n",
       "line 2: appearance has 3 values, line 1's has 2"},
  };
  for (const auto& c : cases) {
    const std::string path = writeText(std::string("recorded_bad_") + c.name + ".jsonl", c.text);
    auto rec = RecordedAnalysis::load(path);
    ASSERT_FALSE(rec) << c.name;
    EXPECT_EQ(rec.error().message, path + ": " + c.error) << c.name;
  }
  auto missing = RecordedAnalysis::load(mimic::testing::processTmp() + "/no_such_trace.jsonl");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("no_such_trace.jsonl: cannot read"), std::string::npos);
}

// A complete 10-frame session of the smile video whose trace.jsonl holds `lines`.
std::string plantedSession(const std::string& name, const std::vector<analysis::FaceFit>& fits) {
  const std::string dir = mimic::testing::processTmp() + "/" + name;
  fs::remove_all(dir);
  auto source = capture::VideoFileSource::open(kVideo, capture::Pacing::kFast);
  EXPECT_TRUE(source);
  capture::SessionInfo info;
  info.source = kVideo;
  info.width = 640;
  info.height = 360;
  info.fps = 30;
  auto writer = capture::SessionWriter::create(dir, info);
  EXPECT_TRUE(writer);
  if (!source || !writer) return dir;
  for (int i = 0; i < 10; ++i) EXPECT_TRUE(writer->write(**(*source)->next()).has_value());
  EXPECT_TRUE(writer->finish().has_value());
  auto trace = TraceWriter::open(writer->tracePath());
  EXPECT_TRUE(trace);
  for (const analysis::FaceFit& f : fits) trace->write(f, core::StageTimings{});
  EXPECT_TRUE(trace->finish().has_value());
  return dir;
}

std::vector<json> traceLines(const std::string& path) {
  std::vector<json> out;
  auto lines = core::readCompleteLines(path);
  EXPECT_TRUE(lines.has_value()) << path;
  if (lines)
    for (const std::string& l : lines->lines) out.push_back(json::parse(l));
  return out;
}

TEST(RecordedAnalysisReplay, ShowsThePlantedAnalysisAndSkipsFramesWithoutOne) {
  // Landmarks on a slanted line at the image's left edge: the video's face is elsewhere, so a
  // tracker run on these frames could not produce them.
  std::vector<analysis::FaceFit> fits;
  for (int64_t seq : {0, 2, 4, 6, 8}) fits.push_back(plantedFit(seq, 0));
  fits[2].status = analysis::FitStatus::kLost;  // seq 4: the face was lost live
  const std::string dir = plantedSession("session_planted", fits);
  const std::string trace = mimic::testing::processTmp() + "/planted_replay.jsonl";
  auto r = runMimic("replay " + dir + " --headless --pace fast --analysis recorded --trace " + trace,
                    "replay_planted");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.err.find("replay: analysis: recorded (" + dir + "/trace.jsonl: 5 frames, 4 tracked)"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("tracker:"), std::string::npos) << "no tracker is made: " << r.err;
  EXPECT_NE(r.err.find("replay: 5 frames have no recorded analysis (the live run dropped them) "
                       "and were skipped"),
            std::string::npos)
      << r.err;
  const auto lines = traceLines(trace);
  ASSERT_EQ(lines.size(), 5u);
  for (size_t k = 0; k < lines.size(); ++k) {
    const analysis::FaceFit& want = fits[k];
    const json& got = lines[k];
    EXPECT_EQ(got["seq"].get<int64_t>(), want.seq);
    EXPECT_EQ(got["ts_us"].get<int64_t>(), want.timestampUs);
    EXPECT_EQ(got["status"], want.ok() ? "ok" : "lost");
    EXPECT_TRUE(got["timings_us"].contains("recorded"));
    EXPECT_FALSE(got["timings_us"].contains("track"));
    if (!want.ok()) {
      EXPECT_TRUE(got["landmarks"].empty());
      continue;
    }
    ASSERT_EQ(got["landmarks"].size(), 68u);
    for (int i = 0; i < analysis::kNumLandmarks; ++i) {
      EXPECT_EQ(got["landmarks"][i][0].get<float>(), static_cast<float>(want.landmarksPx[i].x())) << k << " " << i;
      EXPECT_EQ(got["landmarks"][i][1].get<float>(), static_cast<float>(want.landmarksPx[i].y())) << k << " " << i;
    }
    EXPECT_FLOAT_EQ(got["pose"]["yaw"].get<float>(), want.headPose.yawDeg);
    EXPECT_EQ(got["fit"]["source"], "aam");
  }
}

TEST(RecordedAnalysisReplay, ReadsExpressionsFromTheRecordedAppearance) {
  auto person = std::make_shared<const analysis::PersonModel>(testing::syntheticPersonModel());
  const std::string model = mimic::testing::processTmp() + "/recorded_person.model";
  ASSERT_TRUE(analysis::savePersonModel(*person, model).has_value());
  auto reader = analysis::ExpressionReader::create(person);
  ASSERT_TRUE(reader) << reader.error().message;
  const int modes = static_cast<int>(person->aam.appearance.numModes());
  ASSERT_GT(modes, 1);
  std::vector<analysis::FaceFit> fits;
  for (int64_t seq = 0; seq < 10; ++seq) {
    analysis::FaceFit f = plantedFit(seq, modes);
    // Appearance along different directions and strengths per frame (multiples of 1/8: exact
    // in the trace's %.5g).
    f.appearance.setZero();
    f.appearance(seq % modes) = 0.25f * static_cast<float>(seq + 1) * ((seq % 2) ? -1.f : 1.f);
    fits.push_back(f);
  }
  const std::string dir = plantedSession("session_planted_person", fits);
  const std::string trace = mimic::testing::processTmp() + "/planted_person_replay.jsonl";
  auto r = runMimic("replay " + dir + " --headless --pace fast --analysis recorded --person " +
                        model + " --trace " + trace,
                    "replay_planted_person");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const auto lines = traceLines(trace);
  ASSERT_EQ(lines.size(), 10u);
  int distinct = 0;
  for (size_t k = 0; k < lines.size(); ++k) {
    const analysis::ExpressionReading want = reader->readAppearance(fits[k].appearance);
    const json& m = lines[k]["manifold"];
    ASSERT_EQ(want.valid, !m.is_null()) << k;
    if (m.is_null()) continue;
    EXPECT_NEAR(m["point"][0].get<float>(), want.point.x, 1e-3) << k;
    EXPECT_NEAR(m["point"][1].get<float>(), want.point.y, 1e-3) << k;
    EXPECT_EQ(m["nearest"].get<int>(), want.nearestDirection) << k;
    distinct += std::hypot(want.point.x, want.point.y) > 0.05f;
  }
  EXPECT_GE(distinct, 5) << "the planted appearances are read away from the neutral";
}

TEST(RecordedAnalysisReplay, RefusesWhatItCannotReuse) {
  const std::string dir = plantedSession("session_planted_errors", {plantedFit(0, 0)});
  auto notSession = runMimic("replay " + kVideo + " --headless --analysis recorded", "rec_video");
  EXPECT_EQ(notSession.exitCode, 2);
  EXPECT_EQ(notSession.err, "mimic: error: --analysis recorded needs a session folder from `mimic "
                            "record` (it replays the session's trace.jsonl); " + kVideo +
                                " is not one\n");
  auto loop = runMimic("replay " + dir + " --headless --analysis recorded --loop 2", "rec_loop");
  EXPECT_EQ(loop.exitCode, 2);
  EXPECT_NE(loop.err.find("--analysis recorded plays a session once"), std::string::npos) << loop.err;
  auto tracker =
      runMimic("replay " + dir + " --headless --analysis recorded --tracker dlib", "rec_tracker");
  EXPECT_EQ(tracker.exitCode, 2);
  EXPECT_NE(tracker.err.find("--tracker does nothing with --analysis recorded"), std::string::npos);

  // Recorded without a person model: nothing to read expressions from.
  const std::string model = mimic::testing::processTmp() + "/recorded_errors_person.model";
  const analysis::PersonModel synthetic = testing::syntheticPersonModel();
  ASSERT_TRUE(analysis::savePersonModel(synthetic, model).has_value());
  const int modes = static_cast<int>(synthetic.aam.appearance.numModes());
  auto person = runMimic("replay " + dir + " --headless --analysis recorded --person " + model,
                         "rec_person");
  EXPECT_EQ(person.exitCode, 1);
  EXPECT_EQ(person.err, "mimic: error: " + dir + "/trace.jsonl: the recorded analysis has no "
                        "appearance vectors (recorded without --person): replay with --analysis "
                        "rerun to read expressions with " + model + "\n");
  // With another person model's appearance length.
  const std::string other = plantedSession("session_planted_other", {plantedFit(0, modes + 2)});
  auto mismatch = runMimic("replay " + other + " --headless --analysis recorded --person " + model,
                           "rec_mismatch");
  EXPECT_EQ(mismatch.exitCode, 1);
  EXPECT_NE(mismatch.err.find("/trace.jsonl: the recorded appearance vectors have " +
                              std::to_string(modes + 2) + " values, but " + model + " has " +
                              std::to_string(modes) + " (recorded with another person model)"),
            std::string::npos)
      << mismatch.err;

  // A damaged trace is named with its line.
  std::ofstream(dir + "/trace.jsonl", std::ios::app) << "{\"seq\":1,\"status\":\"ok\"}\n";
  auto damaged = runMimic("replay " + dir + " --headless --analysis recorded", "rec_damaged");
  EXPECT_EQ(damaged.exitCode, 1);
  EXPECT_EQ(damaged.err,
            "mimic: error: " + dir + "/trace.jsonl: line 2: ts_us: missing or not an integer\n");
}

}  // namespace
}  // namespace mimic::app
