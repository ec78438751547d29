// libFuzzer target: the TOML config parser (core::parseConfig), from memory.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  auto config = mimic::core::parseConfig(text, "fuzz.toml");
  if (!config && config.error().message.empty()) __builtin_trap();  // errors must say something
  return 0;
}
