// Avatar files for the correspondence tests (tests/avatar and tests/render): a copy of an avatar
// in a fresh folder of its own, since sidecars and caches are looked for beside or about it.
#pragma once

#include <filesystem>
#include <string>

namespace mimic::testing {

inline std::string copyAvatar(const std::string& from, const std::string& dir,
                              const std::string& name) {
  namespace fs = std::filesystem;
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string to = dir + "/" + name;
  fs::copy_file(from, to);
  return to;
}

}  // namespace mimic::testing
