// core/atomic_file: whole files replaced atomically, append-only logs whose torn tail readers
// ignore; both checked against failures (full file system, rename refused) and SIGKILL at
// random moments in a forked writer.
#include "core/atomic_file.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

namespace mimic::core {
namespace {

namespace fs = std::filesystem;

std::string tmpDir(const std::string& name) {
  const std::string dir = std::string(MIMIC_TEST_TMP) + "/atomic_file_" + name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(AtomicFile, WritesThenReplacesLeavingNoPartial) {
  const std::string path = tmpDir("replace") + "/a.txt";
  ASSERT_TRUE(writeFileAtomic(path, "first\n").has_value());
  EXPECT_EQ(slurp(path), "first\n");
  ASSERT_TRUE(writeFileAtomic(path, "second, longer\n").has_value());
  EXPECT_EQ(slurp(path), "second, longer\n");
  EXPECT_FALSE(fs::exists(path + ".partial"));
  EXPECT_EQ(partialPathFor(path), path + ".partial");
}

TEST(AtomicFile, StreamedWritesAppearOnlyAtCommit) {
  const std::string path = tmpDir("stream") + "/s.bin";
  ASSERT_TRUE(writeFileAtomic(path, "old").has_value());
  std::ofstream(path + ".partial") << "a longer stale partial left by a killed writer";
  auto file = AtomicFile::open(path);
  ASSERT_TRUE(file.has_value()) << file.error().message;
  ASSERT_TRUE(file->write("new ").has_value());
  ASSERT_TRUE(file->write("content").has_value());
  EXPECT_EQ(file->bytesWritten(), 11);
  EXPECT_EQ(slurp(path), "old") << "nothing replaces the file before commit()";
  EXPECT_EQ(slurp(path + ".partial"), "new content");
  ASSERT_TRUE(file->commit().has_value());
  EXPECT_EQ(slurp(path), "new content");
  EXPECT_FALSE(fs::exists(path + ".partial"));
  auto again = file->commit();
  ASSERT_FALSE(again.has_value());
  EXPECT_EQ(again.error().message, path + ": cannot write (file already committed or abandoned)");
}

TEST(AtomicFile, UncommittedFileIsRemovedAndTheOldContentStays) {
  const std::string path = tmpDir("abandon") + "/m.model";
  ASSERT_TRUE(writeFileAtomic(path, "old model").has_value());
  {
    auto file = AtomicFile::open(path);
    ASSERT_TRUE(file.has_value());
    ASSERT_TRUE(file->write("half a new mod").has_value());
    AtomicFile moved = std::move(*file);  // the moved-from object must not remove anything
  }                                       // destroyed without commit
  EXPECT_EQ(slurp(path), "old model");
  EXPECT_FALSE(fs::exists(path + ".partial"));
}

TEST(AtomicFile, RenameRefusedKeepsNothingAndNamesThePath) {
  const std::string dir = tmpDir("rename");
  const std::string path = dir + "/picture.png";
  fs::create_directories(path + "/x");  // a non-empty folder where the file should go
  auto written = writeFileAtomic(path, "png bytes");
  ASSERT_FALSE(written.has_value());
  EXPECT_EQ(written.error().message, path + ": cannot move into place (Is a directory)");
  EXPECT_FALSE(fs::exists(path + ".partial"));
  EXPECT_TRUE(fs::is_directory(path + "/x"));
}

TEST(AtomicFile, MissingFolderNamesThePathAndReason) {
  auto written = writeFileAtomic("/nonexistent-dir/x.csv", "a\n");
  ASSERT_FALSE(written.has_value());
  EXPECT_EQ(written.error().message,
            "/nonexistent-dir/x.csv: cannot write (No such file or directory)");
  auto committed = commitPartialFile("/nonexistent-dir/.x.partial.mp4", "/nonexistent-dir/x.mp4");
  ASSERT_FALSE(committed.has_value());
  EXPECT_EQ(committed.error().message,
            "/nonexistent-dir/x.mp4: cannot write (No such file or directory)");
}

TEST(AtomicFile, CommitsAPartialWrittenBySomeoneElse) {
  const std::string dir = tmpDir("commit_partial");
  const std::string partial = dir + "/.v.partial.mp4";
  std::ofstream(partial) << "video";
  ASSERT_TRUE(commitPartialFile(partial, dir + "/v.mp4").has_value());
  EXPECT_EQ(slurp(dir + "/v.mp4"), "video");
  EXPECT_FALSE(fs::exists(partial));
}

// Runs `body` in a forked child and returns its exit status (the child never returns).
template <class F>
int inChild(F body) {
  const pid_t pid = fork();
  if (pid == 0) _exit(body());
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 100 + WTERMSIG(status);
}

TEST(AtomicFile, FullFileSystemLeavesTheOldContent) {
  // A file-size limit makes write(2) fail with EFBIG mid-file, as a full disk does with ENOSPC.
  // In a child, so the limit and the ignored SIGXFSZ stay there.
  const std::string dir = tmpDir("full");
  const std::string path = dir + "/model";
  ASSERT_TRUE(writeFileAtomic(path, "old content").has_value());
  const std::string message = dir + "/message";
  const int status = inChild([&] {
    signal(SIGXFSZ, SIG_IGN);
    rlimit limit{};
    getrlimit(RLIMIT_FSIZE, &limit);
    const rlim_t hard = limit.rlim_max;
    limit.rlim_cur = 4096;
    setrlimit(RLIMIT_FSIZE, &limit);
    auto written = writeFileAtomic(path, std::string(100000, 'x'));
    if (written) return 1;
    limit.rlim_cur = hard;
    setrlimit(RLIMIT_FSIZE, &limit);
    std::ofstream(message) << written.error().message;
    return 0;
  });
  ASSERT_EQ(status, 0) << "the oversized write must fail";
  EXPECT_EQ(slurp(message), path + ": cannot write (File too large)");
  EXPECT_EQ(slurp(path), "old content");
  EXPECT_FALSE(fs::exists(path + ".partial"));
}

TEST(AppendFile, AppendsWholeRecordsAndTracksTheSize) {
  const std::string path = tmpDir("append") + "/log.csv";
  {
    auto log = AppendFile::open(path, {.truncate = true, .syncEvery = 2});
    ASSERT_TRUE(log.has_value()) << log.error().message;
    ASSERT_TRUE(log->append("a,1\n").has_value());
    ASSERT_TRUE(log->append("b,22\n").has_value());
    EXPECT_EQ(log->size(), 9);
    EXPECT_EQ(log->records(), 2);
    EXPECT_EQ(slurp(path), "a,1\nb,22\n") << "nothing waits in a buffer";
    ASSERT_TRUE(log->close().has_value());
  }
  auto reopened = AppendFile::open(path);
  ASSERT_TRUE(reopened.has_value());
  EXPECT_EQ(reopened->size(), 9) << "appends after what is there";
  ASSERT_TRUE(reopened->append("c,333\n").has_value());
  EXPECT_EQ(slurp(path), "a,1\nb,22\nc,333\n");
  auto truncated = AppendFile::open(path, {.truncate = true});
  ASSERT_TRUE(truncated.has_value());
  EXPECT_EQ(truncated->size(), 0);

  auto missing = AppendFile::open("/nonexistent-dir/log");
  ASSERT_FALSE(missing.has_value());
  EXPECT_EQ(missing.error().message,
            "/nonexistent-dir/log: cannot write (No such file or directory)");
}

TEST(AppendFile, ReaderIgnoresATornLastLine) {
  const std::string path = tmpDir("torn") + "/log";
  std::ofstream(path) << "one\ntwo\nthr";
  auto read = readCompleteLines(path);
  ASSERT_TRUE(read.has_value());
  EXPECT_EQ(read->lines, (std::vector<std::string>{"one", "two"}));
  EXPECT_EQ(read->tornBytes, 3);
  std::ofstream(path) << "one\n\n";
  read = readCompleteLines(path);
  ASSERT_TRUE(read.has_value());
  EXPECT_EQ(read->lines, (std::vector<std::string>{"one", ""}));
  EXPECT_EQ(read->tornBytes, 0);
  auto missing = readCompleteLines(path + ".nope");
  ASSERT_FALSE(missing.has_value());
  EXPECT_EQ(missing.error().message, path + ".nope: cannot read (No such file or directory)");
}

// --- kill -9 ---

// Generation g of a 2 MB file: a header "gen <g> size <n>\n" then bytes that depend on g and
// their position, so any mix of two generations or a short file is detected.
std::string generation(int g) {
  const size_t n = 2 << 20;
  std::string header = "gen " + std::to_string(g) + " size " + std::to_string(n) + "\n";
  std::string s = header;
  s.resize(n);
  for (size_t i = header.size(); i < n; ++i) s[i] = static_cast<char>('a' + (i * 7 + g) % 26);
  return s;
}

// -1 when `bytes` is not one complete generation, else g.
int validGeneration(const std::string& bytes) {
  int g = -1;
  size_t n = 0;
  if (std::sscanf(bytes.c_str(), "gen %d size %zu\n", &g, &n) != 2) return -1;
  return bytes == generation(g) ? g : -1;
}

ino_t inodeOf(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 ? st.st_ino : 0;
}

// Waits until `started` (the child is at work: slow under sanitizers) or 5 s, then a random
// 1 to maxMs ms, then SIGKILLs `pid` and reaps it.
template <class Started>
void killAtRandom(pid_t pid, std::mt19937& rng, int maxMs, Started started) {
  for (int i = 0; i < 5000 && !started(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  std::this_thread::sleep_for(std::chrono::microseconds(1000 + rng() % (maxMs * 1000)));
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "the writer died otherwise";
}

TEST(AtomicFileKill, TargetIsAlwaysTheOldOrACompleteNewFile) {
  const std::string dir = tmpDir("kill");
  const std::string path = dir + "/big.bin";
  ASSERT_TRUE(writeFileAtomic(path, generation(0)).has_value());
  std::mt19937 rng(12);
  int killedMidWrite = 0, lastGeneration = 0, kills = 0;
  // At least 8 kills, and at least 3 of them while a partial existed (a rewrite in progress).
  for (; kills < 60 && (kills < 8 || killedMidWrite < 3); ++kills) {
    fs::remove(path + ".partial");  // the last child's: "partial exists" means this one's
    const pid_t pid = fork();
    if (pid == 0) {
      for (int g = lastGeneration + 1;; ++g)
        if (!writeFileAtomic(path, generation(g))) _exit(3);
    }
    // Every other kill waits for a rewrite to have begun (its partial exists), and every fourth
    // for one to have completed (the rename put a new inode at the path): however slow the
    // child (under TSan on a busy machine no rewrite finished inside the random windows), the
    // generations advance.
    const ino_t before = inodeOf(path);
    killAtRandom(pid, rng, kills % 2 ? 40 : 20, [&] {
      if (kills % 4 == 3) return inodeOf(path) != before;
      return kills % 2 == 1 || fs::exists(path + ".partial");
    });
    if (fs::exists(path + ".partial")) ++killedMidWrite;
    const int g = validGeneration(slurp(path));
    ASSERT_GE(g, lastGeneration) << "kill " << kills << ": " << path << " is torn or went back";
    lastGeneration = g;
    // The next writer starts over the stale partial.
  }
  EXPECT_GE(killedMidWrite, 3);
  EXPECT_GT(lastGeneration, 0) << "the child never completed a rewrite";
}

// Line k of the log: "k,<payload of k-dependent length>,<k>\n" (up to ~64 KB, so a SIGKILL
// often lands inside a write).
std::string logLine(int k) {
  const size_t len = (static_cast<size_t>(k) * 7919u) % 64000u;
  return std::to_string(k) + "," + std::string(len, static_cast<char>('a' + k % 26)) + "," +
         std::to_string(k) + "\n";
}

TEST(AppendFileKill, EveryLineButTheLastIsCompleteAndTheReaderReturnsThem) {
  const std::string path = tmpDir("kill_append") + "/log.txt";
  std::mt19937 rng(7);
  int next = 0;  // the first line the next writer appends
  int torn = 0, kills = 0;
  for (; kills < 60 && (kills < 6 || torn < 2); ++kills) {
    const pid_t pid = fork();
    if (pid == 0) {
      // The lines are made first, so the child spends its time in write(2) once it has started
      // (under sanitizers building them would dominate and kills would rarely tear a line).
      std::vector<std::string> lines;
      for (int k = next; k < next + 150; ++k) lines.push_back(logLine(k));
      auto log = AppendFile::open(path);
      if (!log) _exit(3);
      for (const std::string& line : lines)
        if (!log->append(line)) _exit(4);
      pause();  // all written: wait for the kill
    }
    const auto sizeBefore = fs::exists(path) ? fs::file_size(path) : 0;
    killAtRandom(pid, rng, 8, [&] { return fs::exists(path) && fs::file_size(path) > sizeBefore; });
    auto read = readCompleteLines(path);
    ASSERT_TRUE(read.has_value()) << read.error().message;
    // Complete lines: 0, 1, 2 ... in order, each exactly as written (those before `next` were
    // checked after earlier kills; appending cannot change them, losing them shows in the count).
    ASSERT_GE(static_cast<int>(read->lines.size()), next) << "a complete line was lost";
    for (size_t k = static_cast<size_t>(next); k < read->lines.size(); ++k)
      ASSERT_EQ(read->lines[k] + "\n", logLine(static_cast<int>(k))) << "line " << k;
    const int complete = static_cast<int>(read->lines.size());
    if (read->tornBytes > 0) {
      ++torn;
      const auto size = fs::file_size(path);
      std::string tail(static_cast<size_t>(read->tornBytes), '\0');
      std::ifstream in(path, std::ios::binary);
      in.seekg(static_cast<std::streamoff>(size - tail.size()));
      in.read(tail.data(), static_cast<std::streamsize>(tail.size()));
      EXPECT_EQ(logLine(complete).compare(0, tail.size(), tail), 0)
          << "the torn tail is the start of the next line";
      fs::resize_file(path, size - tail.size());  // what a recovering writer does
    }
    next = complete;
  }
  RecordProperty("kills", kills);
  RecordProperty("torn", torn);
  EXPECT_GE(torn, 2) << "no kill landed inside a write: the test did not test the torn tail";
  EXPECT_GT(next, 0);
}

}  // namespace
}  // namespace mimic::core
