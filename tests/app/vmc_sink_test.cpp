// VMC out (issue 25 item 1, vmc_sink.h): the address parsing and its errors, the head's Unity
// quaternion at known rotations, the bundle as a liblo server receives it, and end to end the
// issue's check: a real `oscdump` (Debian liblo-tools) listening on 127.0.0.1 during a replay of
// franck.webm receives, per displayed frame, 52 Blend/Val messages and one Apply whose values
// are the trace's avatar weights for the same frames.
#include "app/outputs/vmc_sink.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <lo/lo.h>
#include <netinet/in.h>
#include <nlohmann/json.hpp>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "analysis/fitting/head_pose.h"
#include "app/outputs/vrm_presets.h"
#include "avatar/model/arkit_names.h"
#include "run_binary.h"

extern char** environ;

namespace mimic::app {
namespace {

constexpr size_t kArkit = 52, kPresets = 11, kMessagesPerBundle = 52 + 11 + 4;

// ---------------------------------------------------------------------------------------------
// The address.

TEST(VmcAddress, HostAndPortOrTheDefaultPort) {
  auto a = parseVmcAddress("127.0.0.1:9000");
  ASSERT_TRUE(a) << a.error().message;
  EXPECT_EQ(a->host, "127.0.0.1");
  EXPECT_EQ(a->port, 9000);
  a = parseVmcAddress("studio.local");
  ASSERT_TRUE(a) << a.error().message;
  EXPECT_EQ(a->host, "studio.local");
  EXPECT_EQ(a->port, 39539);
  a = parseVmcAddress("[::1]:39540");
  ASSERT_TRUE(a) << a.error().message;
  EXPECT_EQ(a->host, "::1");
  EXPECT_EQ(a->port, 39540);
  a = parseVmcAddress("fe80::1");  // a bare IPv6 address: the default port
  ASSERT_TRUE(a) << a.error().message;
  EXPECT_EQ(a->host, "fe80::1");
  EXPECT_EQ(a->port, 39539);
}

TEST(VmcAddress, MalformedAddressesAreNamedWithWhatIsWrong) {
  const std::pair<const char*, const char*> cases[] = {
      {":39539", "--vmc ':39539': the host is empty (expected HOST:PORT or HOST)"},
      {"", "--vmc '': the host is empty (expected HOST:PORT or HOST)"},
      {"host:", "--vmc 'host:': the port is empty"},
      {"host:0", "--vmc 'host:0': the port '0' is not a number from 1 to 65535"},
      {"host:65536", "--vmc 'host:65536': the port '65536' is not a number from 1 to 65535"},
      {"host:39539x", "--vmc 'host:39539x': the port '39539x' is not a number from 1 to 65535"},
      {"host:-1", "--vmc 'host:-1': the port '-1' is not a number from 1 to 65535"},
      {"my host:1", "--vmc 'my host:1': the host has a space or a control character"},
      {"[::1", "--vmc '[::1': no ']' after the IPv6 address"},
      {"[::1]9000", "--vmc '[::1]9000': expected ':PORT' after ']'"},
  };
  for (const auto& [text, message] : cases) {
    const auto a = parseVmcAddress(text);
    ASSERT_FALSE(a) << text;
    EXPECT_EQ(a.error().message, message);
  }
}

TEST(VmcAddress, AHostThatDoesNotResolveIsNamed) {
  // .invalid never resolves (RFC 6761).
  const auto sink = VmcSink::open("nohost.invalid:39539");
  ASSERT_FALSE(sink);
  EXPECT_EQ(sink.error().message.rfind(
                "--vmc 'nohost.invalid:39539': cannot resolve the host 'nohost.invalid' (", 0),
            0u)
      << sink.error().message;
}

// ---------------------------------------------------------------------------------------------
// The head's quaternion.

void expectQuaternion(const std::array<float, 4>& q, const std::array<double, 4>& want,
                      const char* what) {
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(q[i], want[i], 1e-6) << what << " component " << i;
}

TEST(VmcHead, KnownRotationsGiveTheUnityQuaternionsWorkedOutByHand) {
  // Unity's frame: x right, y up, z forward (left-handed); a VRM avatar faces +z, so its own
  // left is -x. mimic's frame: x to the avatar's left, y up, z forward (right-handed).
  // Yaw 30 (mimic: the face turns to the avatar's own left): in Unity that is Euler(0, -30, 0),
  // a rotation of -30 degrees about y: (0, sin(-15), 0, cos(-15)) = (0, -0.258819, 0, 0.965926).
  expectQuaternion(unityHeadQuaternion({.yawDeg = 30}), {0, -0.2588190, 0, 0.9659258}, "yaw 30");
  // Pitch 20 (head down): Unity's Euler(20, 0, 0) pitches down: (sin 10, 0, 0, cos 10).
  expectQuaternion(unityHeadQuaternion({.pitchDeg = 20}), {0.1736482, 0, 0, 0.9848078}, "pitch 20");
  // Roll 10 (counter-clockwise as the viewer sees the face: the head tilts to the avatar's
  // right shoulder, +x in Unity): Euler(0, 0, -10): (0, 0, sin(-5), cos(-5)).
  expectQuaternion(unityHeadQuaternion({.rollDeg = 10}), {0, 0, -0.0871557, 0.9961947}, "roll 10");
  expectQuaternion(unityHeadQuaternion({}), {0, 0, 0, 1}, "rest");
}

TEST(VmcHead, AnyRotationIsMimicsRendererRotationSeenInUnitysFrame) {
  // Independent ground truth: the renderer's rotation from the project's own convention
  // (head_pose.h: the image-frame rotation is F R_render F, F = diag(1, -1, -1)), taken to
  // Unity's frame by S = diag(-1, 1, 1); the quaternion read as a rotation matrix must equal it.
  const Eigen::Matrix3f F = Eigen::Vector3f(1, -1, -1).asDiagonal();
  const Eigen::Matrix3f S = Eigen::Vector3f(-1, 1, 1).asDiagonal();
  for (const auto& [yaw, pitch, roll] : {std::tuple{25.f, -15.f, 8.f}, std::tuple{-40.f, 12.f, -20.f},
                                         std::tuple{5.f, 30.f, 0.f}, std::tuple{0.f, -10.f, 35.f}}) {
    const Eigen::Matrix3f render = F * analysis::rotationFromAngles(yaw, pitch, roll) * F;
    const Eigen::Matrix3f unity = S * render * S;
    const auto q = unityHeadQuaternion({.yawDeg = yaw, .pitchDeg = pitch, .rollDeg = roll});
    const Eigen::Matrix3f fromQ = Eigen::Quaternionf(q[3], q[0], q[1], q[2]).toRotationMatrix();
    EXPECT_LT((fromQ - unity).cwiseAbs().maxCoeff(), 1e-5f)
        << "yaw " << yaw << " pitch " << pitch << " roll " << roll << "\n" << fromQ << "\n" << unity;
    EXPECT_NEAR(Eigen::Vector4f(q[0], q[1], q[2], q[3]).norm(), 1.f, 1e-6f);
  }
}

// ---------------------------------------------------------------------------------------------
// The bundle, received by a liblo server in this process.

struct Message {
  std::string path, types;
  std::vector<std::string> strings;
  std::vector<float> floats;
  std::vector<int> ints;
};

struct Receiver {
  lo_server server = nullptr;
  int bundlesStarted = 0, bundlesEnded = 0;
  std::vector<Message> messages;
  std::string error;

  Receiver() {
    server = lo_server_new_with_proto(nullptr, LO_UDP, nullptr);  // a free port
    if (!server) return;
    lo_server_add_bundle_handlers(
        server,
        [](lo_timetag, void* self) {
          ++static_cast<Receiver*>(self)->bundlesStarted;
          return 0;
        },
        [](void* self) {
          ++static_cast<Receiver*>(self)->bundlesEnded;
          return 0;
        },
        this);
    lo_server_add_method(
        server, nullptr, nullptr,
        [](const char* path, const char* types, lo_arg** argv, int argc, lo_message, void* self) {
          Message m{path, types, {}, {}, {}};
          for (int i = 0; i < argc; ++i) switch (types[i]) {
              case 's': m.strings.emplace_back(&argv[i]->s); break;
              case 'f': m.floats.push_back(argv[i]->f); break;
              case 'i': m.ints.push_back(argv[i]->i); break;
              default: static_cast<Receiver*>(self)->error = std::string("type ") + types[i];
            }
          static_cast<Receiver*>(self)->messages.push_back(std::move(m));
          return 0;
        },
        this);
  }
  ~Receiver() {
    if (server) lo_server_free(server);
  }
  int port() const { return lo_server_get_port(server); }
  // Receives until `bundles` bundles have ended or nothing comes for a second.
  void receive(int bundles) {
    while (bundlesEnded < bundles && lo_server_recv_noblock(server, 1000) > 0) {
    }
  }
};

struct Frame {
  std::array<float, 52> arkit{};
  avatar::AvatarPose pose;
  analysis::ExpressionReading reading;
  std::string label;
  SinkFrame sink(int64_t seq, int64_t timestampUs) const {
    SinkFrame f;
    f.seq = seq;
    f.timestampUs = timestampUs;
    f.pose = &pose;
    f.arkit = arkit;
    f.reading = &reading;
    f.label = label;
    return f;
  }
};

TEST(VmcSink, OneBundlePerFrameCarriesEveryWeightThePresetsTheHeadAndTheTime) {
  Receiver rx;
  ASSERT_NE(rx.server, nullptr) << "no liblo server";
  auto sink = VmcSink::open("127.0.0.1:" + std::to_string(rx.port()));
  ASSERT_TRUE(sink) << sink.error().message;
  EXPECT_EQ(std::string((*sink)->name()), "VMC 127.0.0.1:" + std::to_string(rx.port()));
  // Weights k/64 + 0.1 (distinct, exact in float; the smile 0.78), yaw 30, a joyful reading of
  // intensity 0.9.
  Frame f;
  for (size_t k = 0; k < kArkit; ++k) f.arkit[k] = static_cast<float>(k) / 64.f + 0.1f;
  f.pose.head = {.yawDeg = 30};
  f.reading.valid = true;
  f.reading.radius = 0.9f;
  f.label = "joy";
  ASSERT_TRUE((*sink)->write(f.sink(7, 5'000'000)));
  Frame g = f;  // 40 ms later, pitched down 20 degrees, the face lost (no reading)
  g.pose.head = {.pitchDeg = 20};
  g.reading.valid = false;
  g.label = "";
  g.arkit.fill(0.f);
  ASSERT_TRUE((*sink)->write(g.sink(8, 5'040'000)));
  rx.receive(2);
  ASSERT_TRUE(rx.error.empty()) << rx.error;
  ASSERT_EQ(rx.bundlesStarted, 2);
  ASSERT_EQ(rx.bundlesEnded, 2);
  ASSERT_EQ(rx.messages.size(), 2 * kMessagesPerBundle);
  EXPECT_EQ((*sink)->sent(), 2);
  EXPECT_EQ((*sink)->undelivered(), 0);

  for (int b = 0; b < 2; ++b) {
    const Frame& in = b == 0 ? f : g;
    const Message* m = &rx.messages[b * kMessagesPerBundle];
    const auto presets = vrmPresets(in.arkit, b == 0 ? "joy" : "", b == 0 ? 0.9f : 0.f);
    for (size_t k = 0; k < kArkit + kPresets; ++k, ++m) {
      ASSERT_EQ(m->path, "/VMC/Ext/Blend/Val") << k;
      ASSERT_EQ(m->types, "sf") << k;
      if (k < kArkit) {
        EXPECT_EQ(m->strings[0], avatar::kArkitNames[k]);
        EXPECT_EQ(m->floats[0], in.arkit[k]) << m->strings[0];
      } else {
        EXPECT_EQ(m->strings[0], kVrmPresetNames[k - kArkit]);
        EXPECT_EQ(m->floats[0], presets[k - kArkit]) << m->strings[0];
      }
    }
    EXPECT_EQ(m->path, "/VMC/Ext/Blend/Apply");
    EXPECT_EQ(m->types, "");
    ++m;
    ASSERT_EQ(m->path, "/VMC/Ext/Bone/Pos");
    ASSERT_EQ(m->types, "sfffffff");
    EXPECT_EQ(m->strings[0], "Head");
    for (int i = 0; i < 3; ++i) EXPECT_EQ(m->floats[i], 0.f) << "position " << i;
    const std::array<float, 4> q{m->floats[3], m->floats[4], m->floats[5], m->floats[6]};
    if (b == 0)
      expectQuaternion(q, {0, -0.2588190, 0, 0.9659258}, "yaw 30");  // KnownRotations above
    else
      expectQuaternion(q, {0.1736482, 0, 0, 0.9848078}, "pitch 20");
    ++m;
    EXPECT_EQ(m->path, "/VMC/Ext/OK");
    ASSERT_EQ(m->types, "i");
    EXPECT_EQ(m->ints[0], 1);
    ++m;
    EXPECT_EQ(m->path, "/VMC/Ext/T");
    ASSERT_EQ(m->types, "f");
    EXPECT_FLOAT_EQ(m->floats[0], b == 0 ? 0.f : 0.04f);  // seconds since the first frame
  }
  // The joyful reading shows in Joy (max(smile 0.78, 0.9)); the face-lost frame's presets are 0.
  EXPECT_FLOAT_EQ(rx.messages[kArkit + 0].floats[0], 0.9f);
  for (size_t k = 0; k < kPresets; ++k)
    EXPECT_EQ(rx.messages[kMessagesPerBundle + kArkit + k].floats[0], 0.f) << kVrmPresetNames[k];
}

TEST(VmcSink, AnIpv6ReceiverIsNamedInBrackets) {
  auto sink = VmcSink::open("[::1]:39539");
  if (sink)
    EXPECT_EQ(std::string((*sink)->name()), "VMC [::1]:39539");
  else  // a machine without IPv6 loopback: a clear error, not a crash
    EXPECT_EQ(sink.error().message.rfind("--vmc '[::1]:39539': ", 0), 0u) << sink.error().message;
}

TEST(VmcSink, TheBundleFitsOneDatagram) {
  auto sink = VmcSink::open("127.0.0.1:39539");
  ASSERT_TRUE(sink) << sink.error().message;
  // OSC pads every string to 4 bytes: 16 bytes of bundle header; 63 Blend/Val of 4 (element
  // size) + 20 (path) + 4 (",sf") + the padded name (8 to 20) + 4 (float); Apply 32; Bone/Pos 72;
  // OK 24; T 24 (vmc_sink.h quotes the total).
  EXPECT_EQ((*sink)->bundleBytes(), 3056u);
  EXPECT_LT((*sink)->bundleBytes(), 65507u);  // UDP's payload limit over IPv4
}

// A UDP port on 127.0.0.1 that nothing listens on (bound, read and released).
int freeUdpPort() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t n = sizeof a;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n) != 0) {
    ::close(fd);
    return -1;
  }
  ::close(fd);
  return ntohs(a.sin_port);
}

TEST(VmcSink, AReceiverThatIsNotThereIsNoError) {
  const int port = freeUdpPort();
  ASSERT_GT(port, 0);
  auto sink = VmcSink::open("127.0.0.1:" + std::to_string(port));
  ASSERT_TRUE(sink) << sink.error().message;
  Frame f;
  // On loopback the kernel answers the first datagram with "port unreachable", which the
  // connected socket reports on the next send as ECONNREFUSED.
  for (int i = 0; i < 100 && (*sink)->undelivered() == 0; ++i)
    EXPECT_TRUE((*sink)->write(f.sink(i, i * 40'000)));
  EXPECT_GE((*sink)->undelivered(), 1);
}

// ---------------------------------------------------------------------------------------------
// End to end with oscdump.

std::string findOnPath(const std::string& tool) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    const std::filesystem::path p = std::filesystem::path(dir) / tool;
    if (!dir.empty() && ::access(p.c_str(), X_OK) == 0) return p;
  }
  return "";
}

// oscdump listening on a UDP port, its output in a file; stopped (by its PID) on destruction.
class Oscdump {
 public:
  // Starts `stdbuf -oL oscdump -L PORT` on a free port and waits until it prints a probe message
  // sent to 127.0.0.1, so it is listening before the caller sends anything.
  bool start(const std::string& oscdump, const std::string& outPath, std::string* err) {
    out_ = outPath;
    for (int attempt = 0; attempt < 3; ++attempt) {  // another process may take the free port
      port_ = freeUdpPort();
      if (port_ <= 0) continue;
      posix_spawn_file_actions_t actions;
      posix_spawn_file_actions_init(&actions);
      posix_spawn_file_actions_addopen(&actions, 1, out_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      posix_spawn_file_actions_addopen(&actions, 2, (out_ + ".err").c_str(),
                                       O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const std::string port = std::to_string(port_);
      // stdbuf -oL and -L: line-buffered even into a file, so each message is there as it comes.
      const char* argv[] = {"stdbuf", "-oL", oscdump.c_str(), "-L", port.c_str(), nullptr};
      const int rc = posix_spawnp(&pid_, "stdbuf", &actions, nullptr, const_cast<char**>(argv), environ);
      posix_spawn_file_actions_destroy(&actions);
      if (rc != 0) {
        *err = std::string("cannot start oscdump: ") + std::strerror(rc);
        return false;
      }
      if (waitFor("/mimic/probe", true)) return true;
      stop();
    }
    *err = "oscdump did not receive a probe on 127.0.0.1 (" + mimic::testing::readFile(out_ + ".err") + ")";
    return false;
  }
  // Sends `path` to oscdump until it has printed it (once is enough on loopback; a probe sent
  // before oscdump has bound its socket is lost, hence the repeats). False when oscdump exits or
  // nothing shows for 30 s.
  bool waitFor(const std::string& path, bool repeat) {
    lo_address to = lo_address_new("127.0.0.1", std::to_string(port_).c_str());
    bool seen = false;
    for (int i = 0; i < 600 && !seen; ++i) {
      if (repeat || i == 0) lo_send(to, path.c_str(), "");
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      seen = mimic::testing::readFile(out_).find(path) != std::string::npos;
      int status = 0;
      if (!seen && ::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        break;
      }
    }
    lo_address_free(to);
    return seen;
  }
  void stop() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      ::waitpid(pid_, nullptr, 0);
      pid_ = -1;
    }
  }
  ~Oscdump() { stop(); }
  int port() const { return port_; }

 private:
  std::string out_;
  int port_ = -1;
  pid_t pid_ = -1;
};

// One printed OSC message: `eed41c4d.4e4bcad9 /VMC/Ext/Blend/Val sf "jawOpen" 0.123400` (the
// bundle's or the arrival's time tag first, then the path, the type tags and the arguments).
struct Dumped {
  std::string path, types;
  std::vector<std::string> args;
};

std::vector<Dumped> parseOscdump(const std::string& text) {
  std::vector<Dumped> out;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    std::istringstream words(line);
    Dumped d;
    std::string timeTag;
    words >> timeTag >> d.path;
    if (d.path.rfind("/VMC/", 0) != 0) continue;  // the test's probes
    words >> d.types;
    for (std::string w; words >> w;) {
      if (w.size() >= 2 && w.front() == '"' && w.back() == '"') w = w.substr(1, w.size() - 2);
      d.args.push_back(w);
    }
    out.push_back(std::move(d));
  }
  return out;
}

struct TraceFrame {
  int64_t tsUs = 0;
  std::map<std::string, double> weights;
  avatar::HeadRotation head;
};

std::vector<TraceFrame> readTrace(const std::string& path) {
  std::vector<TraceFrame> frames;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    const nlohmann::json j = nlohmann::json::parse(line);
    TraceFrame f;
    f.tsUs = j.at("ts_us").get<int64_t>();
    const nlohmann::json& a = j.at("avatar");
    for (const auto& [name, w] : a.at("weights").items()) f.weights[name] = w.get<double>();
    f.head = {a.at("head").at("yaw").get<float>(), a.at("head").at("pitch").get<float>(),
              a.at("head").at("roll").get<float>()};
    frames.push_back(std::move(f));
  }
  return frames;
}

// What oscdump printed during one replay, and the replay's trace.
struct VmcRun {
  std::vector<TraceFrame> trace;
  std::vector<Dumped> got;
  std::map<std::string, std::vector<double>> presets;  // per frame, by preset name
};

// Runs `mimic replay <replayArgs> --headless --trace T --vmc 127.0.0.1:PORT` with oscdump on PORT,
// and checks what the issue asks: per displayed frame, one bundle of 52 Blend/Val under the ARKit
// names whose values are the trace's avatar weights for that frame, the 11 presets, one Apply,
// the head as unityHeadQuaternion of the trace's head, OK 1 and T the frame's time.
void replayIntoOscdump(const std::string& replayArgs, const std::string& tag, size_t frames, VmcRun& run) {
  const std::string oscdump = findOnPath("oscdump");
  if (oscdump.empty()) GTEST_SKIP() << "oscdump (Debian liblo-tools) is not installed: run scripts/setup";
  ASSERT_FALSE(findOnPath("stdbuf").empty()) << "stdbuf (coreutils) not found";
  const std::string dir = mimic::testing::processTmp();
  Oscdump dump;
  std::string err;
  ASSERT_TRUE(dump.start(oscdump, dir + "/" + tag + "_oscdump.txt", &err)) << err;
  const std::string trace = dir + "/" + tag + "_trace.jsonl";
  // No pacing: on loopback a datagram is lost only when the receiver's socket buffer overflows
  // (the default 208 KB holds some 40 bundles of 3 KB with the kernel's overhead), and oscdump
  // prints a bundle far faster than mimic analyses a frame.
  const mimic::testing::RunResult r = mimic::testing::runMimic(
      "replay " + replayArgs + " --headless --trace " + trace + " --vmc 127.0.0.1:" +
          std::to_string(dump.port()),
      tag);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(r.out.find("not delivered"), std::string::npos) << r.out;  // spdlog logs to stdout
  // Datagrams to one socket arrive in order: once the end probe is printed, so is every bundle.
  ASSERT_TRUE(dump.waitFor("/mimic/end", false)) << "oscdump did not print the end probe";
  dump.stop();

  run.trace = readTrace(trace);
  ASSERT_EQ(run.trace.size(), frames);
  run.got = parseOscdump(mimic::testing::readFile(dir + "/" + tag + "_oscdump.txt"));
  ASSERT_EQ(run.got.size(), run.trace.size() * kMessagesPerBundle);
  double largest = 0;
  for (size_t f = 0; f < run.trace.size(); ++f) {
    const Dumped* m = &run.got[f * kMessagesPerBundle];
    const TraceFrame& t = run.trace[f];
    for (size_t k = 0; k < kArkit; ++k, ++m) {
      ASSERT_EQ(m->path, "/VMC/Ext/Blend/Val") << "frame " << f << " message " << k;
      ASSERT_EQ(m->types, "sf");
      ASSERT_EQ(m->args.size(), 2u);
      ASSERT_EQ(m->args[0], avatar::kArkitNames[k]) << "frame " << f;
      const auto it = t.weights.find(m->args[0]);  // the default head's channels: ARKit names
      const double want = it == t.weights.end() ? 0.0 : it->second;
      // The trace prints 4 decimals (rounding <= 5e-5), oscdump 6.
      EXPECT_NEAR(std::stod(m->args[1]), want, 5.1e-5) << "frame " << f << " " << m->args[0];
      largest = std::max(largest, want);
    }
    for (size_t k = 0; k < kPresets; ++k, ++m) {
      ASSERT_EQ(m->path, "/VMC/Ext/Blend/Val");
      ASSERT_EQ(m->args.size(), 2u);
      EXPECT_EQ(m->args[0], kVrmPresetNames[k]);
      const double v = std::stod(m->args[1]);
      EXPECT_TRUE(v >= 0 && v <= 1) << kVrmPresetNames[k] << " " << v;
      run.presets[m->args[0]].push_back(v);
    }
    EXPECT_EQ(m->path, "/VMC/Ext/Blend/Apply") << "frame " << f;
    ++m;
    ASSERT_EQ(m->path, "/VMC/Ext/Bone/Pos") << "frame " << f;
    ASSERT_EQ(m->args.size(), 8u);
    EXPECT_EQ(m->args[0], "Head");
    // The trace prints the angles to 0.01 degree: a quaternion component moves < 1e-4.
    const auto q = unityHeadQuaternion(t.head);
    for (int i = 0; i < 4; ++i)
      EXPECT_NEAR(std::stod(m->args[4 + i]), q[i], 1e-4) << "frame " << f << " q" << i;
    ++m;
    EXPECT_EQ(m->path, "/VMC/Ext/OK");
    EXPECT_EQ(m->args.at(0), "1");
    ++m;
    ASSERT_EQ(m->path, "/VMC/Ext/T");
    EXPECT_NEAR(std::stod(m->args.at(0)), (t.tsUs - run.trace[0].tsUs) * 1e-6, 1e-5) << "frame " << f;
  }
  EXPECT_GT(largest, 0.2) << "the avatar hardly moved: the comparison proves little";
}

double meanOf(const std::vector<double>& v, size_t from, size_t to) {
  double sum = 0;
  for (size_t i = from; i < to; ++i) sum += v.at(i);
  return sum / static_cast<double>(to - from);
}

const std::string kFranck = std::string(MIMIC_SOURCE_DIR) + "/recordings/franck.webm";

TEST(VmcOut, OscdumpReceivesEveryDisplayedFrameWithTheTracesWeights) {
  // Without a person model the avatar follows the landmarks.
  ASSERT_TRUE(std::filesystem::exists(kFranck)) << kFranck << ": run scripts/setup";
  VmcRun run;
  replayIntoOscdump(kFranck + " --max-frames 100", "vmc_landmarks", 100, run);
}

TEST(VmcOut, TheMimicDriveSendsItsWeightsAndFrancksLaughsAsJoy) {
  // franck.webm: Franck laughs around frames 40-100, then talks calmly (avatar_drive_test); a
  // person model from its first 600 frames (shared with that test), the mimic drive.
  ASSERT_TRUE(std::filesystem::exists(kFranck)) << kFranck << ": run scripts/setup";
  std::string err;
  const std::string model = mimic::testing::calibratedOnce(kFranck + " --max-frames 600", "franck600", &err);
  ASSERT_FALSE(model.empty()) << err;
  VmcRun run;
  replayIntoOscdump(kFranck + " --person " + model + " --drive mimic --max-frames 200", "vmc_mimic",
                    200, run);
  if (HasFatalFailure() || IsSkipped()) return;
  const double laugh = meanOf(run.presets["Joy"], 60, 85), calm = meanOf(run.presets["Joy"], 140, 200);
  EXPECT_GT(laugh, 0.6) << "Joy while laughing";
  EXPECT_GT(laugh, calm + 0.4) << "Joy laughing " << laugh << ", calm " << calm;
}

TEST(VmcOut, AReceiverThatIsNotThereWarnsOnceAndTheReplaySucceeds) {
  const std::string& video = kFranck;
  ASSERT_TRUE(std::filesystem::exists(video)) << video << ": run scripts/setup";
  const int port = freeUdpPort();
  ASSERT_GT(port, 0);
  const mimic::testing::RunResult r = mimic::testing::runMimic(
      "replay " + video + " --headless --max-frames 30 --vmc 127.0.0.1:" + std::to_string(port),
      "vmc_nobody");
  EXPECT_EQ(r.exitCode, 0) << r.err;
  const std::string warning = "VMC 127.0.0.1:" + std::to_string(port) + ": a bundle was not delivered (";
  const std::string log = r.out + r.err;  // spdlog's default logger writes to stdout
  size_t count = 0;
  for (size_t at = log.find(warning); at != std::string::npos; at = log.find(warning, at + 1))
    ++count;
  EXPECT_EQ(count, 1u) << log;
}

TEST(VmcOut, AMalformedAddressStopsTheRunNamingIt) {
  const std::string& video = kFranck;
  const mimic::testing::RunResult r =
      mimic::testing::runMimic("replay " + video + " --headless --max-frames 5 --vmc :39539", "vmc_bad");
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.err.find("--vmc ':39539': the host is empty (expected HOST:PORT or HOST)"),
            std::string::npos)
      << r.err;
}

}  // namespace
}  // namespace mimic::app
