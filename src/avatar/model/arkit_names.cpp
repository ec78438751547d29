#include "avatar/model/arkit_names.h"

#include <cctype>
#include <unordered_map>

namespace mimic::avatar {
namespace {

std::string normalise(std::string_view name) {
  if (auto dot = name.rfind('.'); dot != std::string_view::npos) name = name.substr(dot + 1);
  std::string out;
  for (char c : name)
    if (c != '_' && c != '-' && c != ' ')
      out.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
  return out;
}

// Keys: the normalised full name ("eyeblinkleft") and the short side form ("eyeblinkl").
const std::unordered_map<std::string, std::string>& table() {
  static const auto* map = [] {
    auto* m = new std::unordered_map<std::string, std::string>;
    for (std::string_view n : kArkitNames) {
      std::string key = normalise(n);
      (*m)[key] = std::string(n);
      for (auto [side, letter] : {std::pair{"left", "l"}, std::pair{"right", "r"}}) {
        std::string s = side;
        if (key.size() > s.size() && key.compare(key.size() - s.size(), s.size(), s) == 0)
          (*m)[key.substr(0, key.size() - s.size()) + letter] = std::string(n);
      }
    }
    return m;
  }();
  return *map;
}

}  // namespace

std::optional<std::string> canonicalArkitName(std::string_view name) {
  const auto& t = table();
  auto it = t.find(normalise(name));
  if (it == t.end()) return std::nullopt;
  return it->second;
}

}  // namespace mimic::avatar
