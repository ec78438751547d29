#include "app/command.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>

namespace mimic::app {

const core::Config* CommandContext::config() {
  if (loaded_) return &*loaded_;
  std::string path = configPath;
  if (path.empty()) {
    if (const char* env = std::getenv("MIMIC_CONFIG"); env && *env)
      path = env;
    else if (std::filesystem::exists("config/mimic.toml"))
      path = "config/mimic.toml";
  }
  if (path.empty()) {
    loaded_.emplace();
    return &*loaded_;
  }
  auto parsed = core::loadConfig(path);
  if (!parsed) {
    fail(parsed.error().message);
    return nullptr;
  }
  loaded_ = std::move(*parsed);
  return &*loaded_;
}

void CommandContext::fail(const std::string& message, int code) {
  std::fprintf(stderr, "mimic: error: %s\n", message.c_str());
  exitCode = code;
}

}  // namespace mimic::app
