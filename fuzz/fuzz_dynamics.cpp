// libFuzzer target: the motion-dynamics file (avatar::loadDynamics and the summary that
// `mimic dynamics-info` prints), through a file.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "avatar/motion/dynamics_params.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string path = mimic::fuzz::writeScratchFile(
      "dynamics.json", std::string_view(reinterpret_cast<const char*>(data), size));
  auto params = mimic::avatar::loadDynamics(path);
  if (!params && params.error().message.empty()) __builtin_trap();
  if (params) (void)mimic::avatar::summarizeDynamicsFile(path);
  return 0;
}
