// Runs the built `mimic` binary as a user would, capturing exit code and output.
#pragma once

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>

namespace mimic::testing {

struct RunResult {
  int exitCode = -1;
  std::string out;
  std::string err;
};

inline std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A scratch folder of this test process: CTest runs each test in its own process, several at
// once, and suites that produce outputs in SetUpTestSuite must not share file names.
inline const std::string& processTmp() {
  static const std::string dir = [] {
    std::string d = std::string(MIMIC_TEST_TMP) + "/p" + std::to_string(::getpid());
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

// `args` is appended to the binary path verbatim (the caller quotes as needed).
// `prefix` goes before the binary (e.g. "timeout -s INT 2 ").
inline RunResult runMimic(const std::string& args, const std::string& tag,
                          const std::string& prefix = "") {
  const std::string base = processTmp() + "/run_" + tag;
  const std::string command = std::string("cd ") + MIMIC_TEST_TMP + " && " + prefix + MIMIC_BINARY + " " +
                              args + " >" + base + ".out 2>" + base + ".err </dev/null";
  const int status = std::system(command.c_str());
  RunResult r;
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = readFile(base + ".out");
  r.err = readFile(base + ".err");
  return r;
}

// A person model calibrated by `mimic calibrate <args> --out ...`, made once per build of the
// binary and shared by the test processes (CTest runs each test in its own process, several at
// once): calibrated into this process's folder, then renamed into MIMIC_TEST_TMP under `name`
// and the binary's time stamp, so a concurrent process sees a complete model or none. Empty
// (and `err` set) when calibration fails.
inline std::string calibratedOnce(const std::string& args, const std::string& name, std::string* err) {
  namespace fs = std::filesystem;
  const auto stamp = fs::last_write_time(MIMIC_BINARY).time_since_epoch().count();
  const std::string cached = std::string(MIMIC_TEST_TMP) + "/" + name + "_" + std::to_string(stamp) + ".model";
  if (fs::exists(cached)) return cached;
  const std::string mine = processTmp() + "/" + name + ".model";
  const RunResult r = runMimic("calibrate " + args + " --out " + mine, "calibrate_" + name);
  if (r.exitCode != 0) {
    *err = "mimic calibrate " + args + ": exit " + std::to_string(r.exitCode) + "\n" + r.err;
    return "";
  }
  std::error_code ec;
  fs::rename(mine, cached, ec);
  return fs::exists(cached) ? cached : mine;
}

}  // namespace mimic::testing
