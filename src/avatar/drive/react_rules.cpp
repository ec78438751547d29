#include "avatar/drive/react_rules.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <toml++/toml.h>

namespace mimic::avatar {
namespace {

std::string at(const std::string& source, const toml::source_region& region) {
  return region.begin.line > 0 ? source + ":" + std::to_string(region.begin.line) : source;
}

std::string describe(const toml::node& node) {
  std::ostringstream out;
  if (node.is_string()) out << '"' << node.as_string()->get() << '"';
  else if (node.is_table()) out << "a table";
  else if (node.is_array()) out << "an array";
  else node.visit([&](auto&& value) { out << value; });
  return out.str();
}

std::optional<double> number(const toml::node& node) {
  if (node.is_integer()) return static_cast<double>(node.as_integer()->get());
  if (node.is_floating_point()) return node.as_floating_point()->get();
  return std::nullopt;
}

// Reads one rule's keys; returns the problem ("key: expected ...") or "".
class RuleReader {
 public:
  explicit RuleReader(ReactRule& rule) : r_(rule) {}

  std::string key(const std::string& k, const toml::node& n) {
    if (k == "name") return text(n, r_.name);
    if (k == "label") return text(n, r_.label);
    if (k == "angle") return pair(n, r_.angleDeg, -360.0, 720.0, "[from, to] in degrees");
    if (k == "radius") return pair(n, r_.radius, 0.0, 1.0, "[lo, hi] in [0, 1]");
    if (k == "min_intensity") return scalar(n, r_.minIntensity, 0.0, 1.0);
    if (k == "held") return seconds(n, r_.heldS);
    if (k == "target_intensity") return scalar(n, r_.targetIntensity, 0.0, 1.0);
    if (k == "delay") return seconds(n, r_.delayS);
    if (k == "hold") return seconds(n, r_.holdS);
    if (k == "target") {
      if (n.is_string()) return text(n, r_.targetLabel);
      std::optional<std::array<float, 2>> p;
      if (std::string e = pair(n, p, -1.0, 1.0, "a label or a disk point [x, y]"); !e.empty())
        return e;
      if (std::hypot((*p)[0], (*p)[1]) > 1.0f + 1e-4f)
        return "expected a disk point inside the unit disk, got " + describe(n);
      r_.targetPoint = cv::Point2f((*p)[0], (*p)[1]);
      return {};
    }
    return "unknown key (keys: name, label, angle, radius, min_intensity, held, target, "
           "target_intensity, delay, hold)";
  }

 private:
  static std::string text(const toml::node& n, std::string& out) {
    if (!n.is_string() || n.as_string()->get().empty())
      return "expected a non-empty string, got " + describe(n);
    out = n.as_string()->get();
    return {};
  }
  template <class T>
  static std::string scalar(const toml::node& n, T& out, double lo, double hi) {
    const auto v = number(n);
    if (!v || !(*v >= lo && *v <= hi))
      return "expected a number in [" + fmt(lo) + ", " + fmt(hi) + "], got " + describe(n);
    out = static_cast<T>(*v);
    return {};
  }
  static std::string seconds(const toml::node& n, double& out) {
    const auto v = number(n);
    if (!v || !(*v >= 0 && *v <= 3600)) return "expected seconds in [0, 3600], got " + describe(n);
    out = *v;
    return {};
  }
  static std::string pair(const toml::node& n, std::optional<std::array<float, 2>>& out,
                          double lo, double hi, const char* what) {
    const toml::array* a = n.as_array();
    std::array<float, 2> v{};
    bool ok = a && a->size() == 2;
    for (size_t i = 0; ok && i < 2; ++i) {
      const auto x = number(*a->get(i));
      ok = x && *x >= lo && *x <= hi;
      if (ok) v[i] = static_cast<float>(*x);
    }
    if (!ok) return std::string("expected ") + what + ", got " + describe(n);
    out = v;
    return {};
  }
  static std::string fmt(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  }
  ReactRule& r_;
};

}  // namespace

core::Result<ReactRules> parseReactRules(const std::string& text, const std::string& sourceName) {
  toml::table root;
  try {
    root = toml::parse(text, sourceName);
  } catch (const toml::parse_error& e) {
    return core::fail(at(sourceName, e.source()) + ": syntax error: " +
                      std::string(e.description()));
  }
  ReactRules out;
  out.source = sourceName;
  for (const auto& [key, node] : root) {
    const std::string k(key.str());
    if (k == "otherwise") {
      const std::string v = node.is_string() ? node.as_string()->get() : "";
      if (v != "mirror" && v != "neutral")
        return core::fail(at(sourceName, node.source()) +
                          ": otherwise: expected \"mirror\" or \"neutral\", got " + describe(node));
      out.otherwise = v == "mirror" ? ReactOtherwise::kMirror : ReactOtherwise::kNeutral;
    } else if (k != "rule") {
      return core::fail(at(sourceName, key.source()) + ": " + k +
                        ": unknown key (expected otherwise and [[rule]] tables)");
    }
  }
  const toml::node* rules = root.get("rule");
  if (!rules) return core::fail(sourceName + ": no [[rule]]: nothing to react to");
  const toml::array* list = rules->as_array();
  if (!list || !list->is_array_of_tables())
    return core::fail(at(sourceName, rules->source()) +
                      ": rule: expected [[rule]] tables, got " + describe(*rules));
  for (size_t i = 0; i < list->size(); ++i) {
    const toml::table& t = *list->get(i)->as_table();
    ReactRule rule;
    RuleReader reader(rule);
    // The name first, so that every later message can give it.
    const std::string fallback = "rule " + std::to_string(i + 1);
    if (const toml::node* n = t.get("name"))
      if (std::string e = reader.key("name", *n); !e.empty())
        return core::fail(at(sourceName, n->source()) + ": " + fallback + ": name: " + e);
    const std::string who = rule.name.empty() ? fallback : "rule '" + rule.name + "'";
    for (const auto& [key, node] : t) {
      const std::string k(key.str());
      if (k == "name") continue;
      if (std::string e = reader.key(k, node); !e.empty())
        return core::fail(at(sourceName, node.source()) + ": " + who + ": " + k + ": " + e);
    }
    const std::string here = at(sourceName, t.source()) + ": " + who;
    if (rule.name.empty()) return core::fail(here + ": name: missing (the HUD and trace show it)");
    for (const ReactRule& other : out.rules)
      if (other.name == rule.name) return core::fail(here + ": name: used by an earlier rule");
    if (rule.targetLabel.empty() && !rule.targetPoint)
      return core::fail(here + ": target: missing (a label or a disk point [x, y])");
    if (rule.label.empty() && !rule.angleDeg && !rule.radius && !t.get("min_intensity"))
      return core::fail(here + ": no condition (give label, angle, radius or min_intensity)");
    if (rule.radius && (*rule.radius)[0] > (*rule.radius)[1])
      return core::fail(here + ": radius: expected lo <= hi");
    out.rules.push_back(std::move(rule));
  }
  return out;
}

core::Result<ReactRules> loadReactRules(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return core::fail(path + ": cannot open react rules (--react)");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parseReactRules(buffer.str(), path);
}

}  // namespace mimic::avatar
