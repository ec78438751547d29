#include "app/outputs/vmc_sink.h"

#include <arpa/inet.h>
#include <lo/lo.h>
#include <netdb.h>
#include <sys/socket.h>
#include <unistd.h>

#include <bit>
#include <cassert>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <spdlog/spdlog.h>

#include "app/outputs/vrm_presets.h"
#include "avatar/model/arkit_names.h"

namespace mimic::app {
namespace {

core::Error addressError(std::string_view text, const std::string& what) {
  return core::Error{"--vmc '" + std::string(text) + "': " + what};
}

constexpr size_t kBundleHeaderBytes = 16;  // "#bundle\0" and the 8-byte time tag

}  // namespace

core::Result<VmcAddress> parseVmcAddress(std::string_view text) {
  VmcAddress a;
  std::string_view host = text, port;
  if (!text.empty() && text.front() == '[') {  // [IPv6]:PORT or [IPv6]
    const size_t close = text.find(']');
    if (close == std::string_view::npos)
      return std::unexpected(addressError(text, "no ']' after the IPv6 address"));
    host = text.substr(1, close - 1);
    const std::string_view rest = text.substr(close + 1);
    if (!rest.empty()) {
      if (rest.front() != ':')
        return std::unexpected(addressError(text, "expected ':PORT' after ']'"));
      port = rest.substr(1);
      if (port.empty()) return std::unexpected(addressError(text, "the port is empty"));
    }
  } else if (const size_t colon = text.rfind(':'); colon != std::string_view::npos &&
                                                   text.find(':') == colon) {  // one colon: HOST:PORT
    host = text.substr(0, colon);
    port = text.substr(colon + 1);
    if (port.empty()) return std::unexpected(addressError(text, "the port is empty"));
  }  // else HOST, or a bare IPv6 address (several colons): the default port
  if (host.empty())
    return std::unexpected(addressError(text, "the host is empty (expected HOST:PORT or HOST)"));
  for (const char c : host)
    if (static_cast<unsigned char>(c) <= ' ' || c == 0x7f)
      return std::unexpected(addressError(text, "the host has a space or a control character"));
  a.host = std::string(host);
  if (!port.empty()) {
    unsigned value = 0;
    const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
    if (ec != std::errc{} || end != port.data() + port.size() || value < 1 || value > 65535)
      return std::unexpected(addressError(
          text, "the port '" + std::string(port) + "' is not a number from 1 to 65535"));
    a.port = static_cast<uint16_t>(value);
  }
  return a;
}

std::array<float, 4> unityHeadQuaternion(const avatar::HeadRotation& head) {
  const std::array<double, 4> q = avatar::headQuaternion(head);  // R_mimic = Ry Rx Rz
  // S R S with S = diag(-1, 1, 1): the axis becomes S axis and the angle flips sign.
  return {static_cast<float>(q[0]), static_cast<float>(-q[1]), static_cast<float>(-q[2]),
          static_cast<float>(q[3])};
}

core::Result<std::unique_ptr<VmcSink>> VmcSink::open(std::string_view text) {
  auto address = parseVmcAddress(text);
  if (!address) return std::unexpected(address.error());
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_DGRAM;
  hints.ai_protocol = IPPROTO_UDP;
  hints.ai_flags = AI_NUMERICSERV;
  addrinfo* found = nullptr;
  const std::string port = std::to_string(address->port);
  if (const int rc = ::getaddrinfo(address->host.c_str(), port.c_str(), &hints, &found); rc != 0)
    return std::unexpected(addressError(
        text, "cannot resolve the host '" + address->host + "' (" + ::gai_strerror(rc) + ")"));
  std::unique_ptr<VmcSink> sink(new VmcSink());
  std::string why = "no address";
  for (const addrinfo* ai = found; ai && sink->fd_ < 0; ai = ai->ai_next) {
    const int fd = ::socket(ai->ai_family, ai->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC,
                            ai->ai_protocol);
    if (fd < 0) {
      why = std::strerror(errno);
      continue;
    }
    // Connected: the kernel reports an ICMP "port unreachable" as ECONNREFUSED on a later
    // send, which is how the sink notices that nothing listens.
    if (::connect(fd, ai->ai_addr, ai->ai_addrlen) != 0) {
      why = std::strerror(errno);
      ::close(fd);
      continue;
    }
    sink->fd_ = fd;
  }
  ::freeaddrinfo(found);
  if (sink->fd_ < 0)
    return std::unexpected(addressError(text, "cannot open a UDP socket to it (" + why + ")"));
  const bool ipv6 = address->host.find(':') != std::string::npos;
  sink->name_ = "VMC " + (ipv6 ? "[" + address->host + "]" : address->host) + ":" + port;
  if (auto built = sink->build(); !built) return std::unexpected(built.error());
  return sink;
}

VmcSink::~VmcSink() {
  if (fd_ >= 0) ::close(fd_);
}

core::Result<void> VmcSink::build() {
  // Every float gets a distinct placeholder, so the offsets computed below from OSC's layout
  // are checked against liblo's serialisation.
  struct Message {
    const char* path;
    lo_message m;
    int floats;      // trailing float arguments
    size_t* offset;  // where the first of them lands (null: none to rewrite)
  };
  std::vector<Message> messages;
  float placeholder = 0.25f;
  std::vector<float> placeholders;
  const auto add = [&](const char* path, lo_message m, int floats, size_t* offset) {
    for (int i = 0; i < floats; ++i) {
      lo_message_add_float(m, placeholder);
      placeholders.push_back(placeholder);
      placeholder += 1.f;
    }
    messages.push_back({path, m, floats, offset});
  };
  for (size_t k = 0; k < avatar::kArkitNames.size() + kVrmPresetNames.size(); ++k) {
    lo_message m = lo_message_new();
    const std::string name(k < avatar::kArkitNames.size()
                               ? avatar::kArkitNames[k]
                               : kVrmPresetNames[k - avatar::kArkitNames.size()]);
    lo_message_add_string(m, name.c_str());
    add("/VMC/Ext/Blend/Val", m, 1, &blendOffset_[k]);
  }
  add("/VMC/Ext/Blend/Apply", lo_message_new(), 0, nullptr);
  lo_message bone = lo_message_new();
  lo_message_add_string(bone, "Head");
  add("/VMC/Ext/Bone/Pos", bone, 7, &boneOffset_);
  lo_message ok = lo_message_new();
  lo_message_add_int32(ok, 1);
  add("/VMC/Ext/OK", ok, 0, nullptr);
  add("/VMC/Ext/T", lo_message_new(), 1, &timeOffset_);

  lo_bundle b = lo_bundle_new(LO_TT_IMMEDIATE);
  size_t at = kBundleHeaderBytes;
  for (const Message& msg : messages) {
    lo_bundle_add_message(b, msg.path, msg.m);  // the bundle owns the message from here
    const size_t length = lo_message_length(msg.m, msg.path);
    if (msg.offset) *msg.offset = at + 4 + length - 4 * static_cast<size_t>(msg.floats);
    at += 4 + length;  // an element: its int32 size, then the message
  }
  const size_t length = lo_bundle_length(b);
  bundle_.assign(length, 0);
  size_t written = length;
  const bool serialised = lo_bundle_serialise(b, bundle_.data(), &written) != nullptr;
  lo_bundle_free_recursive(b);
  if (!serialised || written != length || at != length)
    return core::fail(name_ + ": liblo serialised the bundle in " + std::to_string(written) +
                      " bytes, " + std::to_string(at) + " expected");
  // The placeholders must be where the offsets say.
  size_t next = 0;
  for (const Message& msg : messages)
    for (int i = 0; i < msg.floats; ++i) {
      uint32_t be = 0;
      std::memcpy(&be, bundle_.data() + *msg.offset + 4 * i, 4);
      if (std::bit_cast<float>(ntohl(be)) != placeholders[next++])
        return core::fail(name_ + ": the float offsets disagree with liblo's bundle layout");
    }
  return {};
}

void VmcSink::putFloat(size_t offset, float value) {
  const uint32_t be = htonl(std::bit_cast<uint32_t>(value));
  std::memcpy(bundle_.data() + offset, &be, 4);
}

core::Result<void> VmcSink::write(const SinkFrame& frame) {
  const size_t arkitCount = avatar::kArkitNames.size();
  assert(frame.arkit.size() == arkitCount && frame.pose);  // pose_sink.h's contract
  for (size_t k = 0; k < arkitCount; ++k) putFloat(blendOffset_[k], frame.arkit[k]);
  const float intensity = frame.reading && frame.reading->valid ? frame.reading->radius : 0.f;
  const std::array<float, 11> presets = vrmPresets(frame.arkit, frame.label, intensity);
  for (size_t k = 0; k < presets.size(); ++k) putFloat(blendOffset_[arkitCount + k], presets[k]);
  const std::array<float, 4> q = unityHeadQuaternion(frame.pose->head);
  for (int i = 0; i < 3; ++i) putFloat(boneOffset_ + 4 * i, 0.f);
  for (int i = 0; i < 4; ++i) putFloat(boneOffset_ + 12 + 4 * i, q[i]);
  if (!haveFirst_) {
    haveFirst_ = true;
    firstUs_ = frame.timestampUs;
  }
  putFloat(timeOffset_, static_cast<float>(static_cast<double>(frame.timestampUs - firstUs_) * 1e-6));

  if (::send(fd_, bundle_.data(), bundle_.size(), MSG_DONTWAIT | MSG_NOSIGNAL) ==
      static_cast<ssize_t>(bundle_.size())) {
    ++sent_;
    return {};
  }
  const int error = errno;
  ++undelivered_;
  if (!warned_) {
    warned_ = true;
    spdlog::warn("{}: a bundle was not delivered ({}); is the receiver running? mimic goes on "
                 "sending and does not report this again",
                 name_, std::strerror(error));
  }
  return {};
}

}  // namespace mimic::app
