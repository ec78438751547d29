// libFuzzer target: the binary person-model loader (analysis::loadPersonModel), through a file.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "analysis/person_model/person_model.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string path = mimic::fuzz::writeScratchFile(
      "person.mimicmodel", std::string_view(reinterpret_cast<const char*>(data), size));
  auto model = mimic::analysis::loadPersonModel(path);
  if (!model && model.error().message.empty()) __builtin_trap();
  return 0;
}
