// savePersonModel under SIGKILL: a forked child rewrites a person model in a loop and is killed
// at random moments; the file on disk must always load with the real loader (checksum and
// all) and hold one complete generation, never a torn or mixed one (core/atomic_file.h).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <random>
#include <thread>

#include "analysis/person_model/person_model.h"

namespace mimic::analysis {
namespace {

namespace fs = std::filesystem;

// The fixture model made ~2 MB by its embedded dynamics text, which names the generation and
// whose bytes depend on it, so a model of one generation with the text of another is caught.
std::string dynamicsText(int g) {
  std::string s = "{\"generation\":" + std::to_string(g) + ",\"pad\":\"";
  const size_t pad = 2u << 20;
  for (size_t i = 0; i < pad; ++i) s += static_cast<char>('a' + (i + static_cast<size_t>(g)) % 26);
  return s + "\"}";
}

int generationOf(const PersonModel& m) {
  int g = -1;
  if (std::sscanf(m.motionDynamics.c_str(), "{\"generation\":%d", &g) != 1) return -1;
  return m.motionDynamics == dynamicsText(g) ? g : -1;
}

TEST(PersonModelKill, SavedModelIsAlwaysAbsentOrLoadable) {
  auto fixture =
      loadPersonModel(std::string(MIMIC_SOURCE_DIR) + "/tests/fixtures/person_model_v3.mimicpm");
  ASSERT_TRUE(fixture.has_value()) << fixture.error().message;
  const std::string dir = std::string(MIMIC_TEST_TMP) + "/person_model_kill";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string path = dir + "/me.model";

  std::mt19937 rng(3);
  int lastGeneration = -1, loaded = 0, killedMidWrite = 0, kills = 0;
  for (; kills < 40 && (kills < 6 || killedMidWrite < 2); ++kills) {
    fs::remove(path + ".partial");  // the last child's: "partial exists" below means this one's
    const pid_t pid = fork();
    if (pid == 0) {
      PersonModel m = *fixture;
      for (int g = lastGeneration + 1;; ++g) {
        m.motionDynamics = dynamicsText(g);
        if (!savePersonModel(m, path)) _exit(3);
      }
    }
    // Every other kill lands soon after a save has begun (its partial appeared: building the
    // 2 MB payload takes a while), the others at any moment within 300 ms.
    if (kills % 2 == 0) {
      for (int i = 0; i < 5000 && !fs::exists(path + ".partial"); ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      std::this_thread::sleep_for(std::chrono::microseconds(rng() % 20000));
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(5 + rng() % 300));
    }
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status))
        << "the writer stopped by itself (exit " << WEXITSTATUS(status) << ")";
    if (fs::exists(path + ".partial")) ++killedMidWrite;
    if (!fs::exists(path)) {
      ASSERT_EQ(lastGeneration, -1) << "a saved model disappeared";
      continue;
    }
    auto model = loadPersonModel(path);
    ASSERT_TRUE(model.has_value()) << "kill " << kills << ": " << model.error().message;
    const int g = generationOf(*model);
    ASSERT_GE(g, lastGeneration) << "kill " << kills << ": mixed or older content";
    EXPECT_EQ(model->corpusSeq, fixture->corpusSeq);
    lastGeneration = g;
    ++loaded;
  }
  EXPECT_GE(killedMidWrite, 2) << "no kill landed during a save: the test tested nothing";
  EXPECT_GT(loaded, 0);
  EXPECT_GT(lastGeneration, 0);
}

}  // namespace
}  // namespace mimic::analysis
