// Builds a binary glTF (GLB) container from a JSON document and a binary chunk, for tests and for
// fuzz/make_seeds.cpp (which includes it by relative path). Both chunks are padded to 4 bytes as
// the GLB format requires (JSON with spaces, BIN with zeros).
#pragma once

#include <cstdint>
#include <cstring>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace mimic::testing {

inline void putU32(std::vector<uint8_t>& b, uint32_t v) {
  uint8_t bytes[4];
  std::memcpy(bytes, &v, 4);
  b.insert(b.end(), bytes, bytes + 4);
}

inline std::vector<uint8_t> makeGlb(const nlohmann::json& doc, std::vector<uint8_t> bin) {
  std::string text = doc.dump();
  while (text.size() % 4) text.push_back(' ');
  while (bin.size() % 4) bin.push_back(0);
  std::vector<uint8_t> out;
  putU32(out, 0x46546C67);  // "glTF"
  putU32(out, 2);
  putU32(out, static_cast<uint32_t>(28 + text.size() + bin.size()));
  putU32(out, static_cast<uint32_t>(text.size()));
  putU32(out, 0x4E4F534A);  // "JSON"
  out.insert(out.end(), text.begin(), text.end());
  putU32(out, static_cast<uint32_t>(bin.size()));
  putU32(out, 0x004E4942);  // "BIN\0"
  out.insert(out.end(), bin.begin(), bin.end());
  return out;
}

}  // namespace mimic::testing
