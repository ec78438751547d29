// libFuzzer target: the binary person-model loader (analysis::loadPersonModel), through a file.
// The header's payload size and FNV-1a checksum are set to match the (mutated) payload, so the
// fuzzer reaches the payload reader instead of stopping at "checksum mismatch"; the header
// checks themselves are covered by tests/analysis/person_model_test.cpp.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "analysis/person_model/person_model.h"
#include "fuzz_support.h"

namespace {
constexpr size_t kHeaderSize = 24;  // magic 8, version 4, payload size 8, checksum 4

uint32_t fnv1a32(const char* data, size_t size) {
  uint32_t h = 2166136261u;
  for (size_t i = 0; i < size; ++i) {
    h ^= static_cast<uint8_t>(data[i]);
    h *= 16777619u;
  }
  return h;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string bytes(reinterpret_cast<const char*>(data), size);
  if (bytes.size() >= kHeaderSize) {
    const uint64_t payload = bytes.size() - kHeaderSize;
    const uint32_t checksum = fnv1a32(bytes.data() + kHeaderSize, payload);
    std::memcpy(bytes.data() + 12, &payload, 8);
    std::memcpy(bytes.data() + 20, &checksum, 4);
  }
  std::string path = mimic::fuzz::writeScratchFile("person.mimicpm", bytes);
  auto model = mimic::analysis::loadPersonModel(path);
  if (!model && model.error().message.empty()) __builtin_trap();
  return 0;
}
