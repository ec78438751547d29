#include "avatar/motion/dynamics_params.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include "core/atomic_file.h"

namespace mimic::avatar {

MarkerAxes DynamicsParams::markerAxes() const {
  std::vector<MarkerAxis> list;
  for (const AxisDynamics& a : axes) list.push_back({a.marker, a.direction});
  return MarkerAxes::fromList(std::move(list));
}

namespace {

using nlohmann::json;

json vec(const std::vector<double>& v) { return json(v); }
json point(const Eigen::Vector2d& p) { return json::array({p.x(), p.y()}); }

json fitToJson(const NoiseAmplitudeFit& f) {
  return {{"slope", f.slope},
          {"intercept_iod", f.intercept},
          {"correlation", f.correlation},
          {"t_statistic", f.tStatistic},
          {"transitions", f.transitions},
          {"grows_linearly", f.growsLinearly}};
}

// Parsing helpers: throw BadField, caught once in dynamicsFromJson and turned into a Result.
struct BadField {
  std::string message;
};

const json& field(const json& obj, const std::string& key, const std::string& path) {
  if (!obj.is_object()) throw BadField{path + ": expected an object"};
  const auto it = obj.find(key);
  if (it == obj.end()) throw BadField{path + "." + key + ": missing"};
  return *it;
}

double number(const json& obj, const std::string& key, const std::string& path) {
  const json& v = field(obj, key, path);
  if (!v.is_number()) throw BadField{path + "." + key + ": expected a number"};
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw BadField{path + "." + key + ": not finite"};
  return d;
}

std::vector<double> numbers(const json& obj, const std::string& key, const std::string& path,
                            size_t minSize, size_t maxSize) {
  const json& v = field(obj, key, path);
  const std::string range = std::to_string(minSize) + ".." + std::to_string(maxSize);
  if (!v.is_array() || v.size() < minSize || v.size() > maxSize)
    throw BadField{path + "." + key + ": expected " + range + " numbers"};
  std::vector<double> out;
  for (const json& e : v) {
    if (!e.is_number() || !std::isfinite(e.get<double>()))
      throw BadField{path + "." + key + ": expected " + range + " numbers"};
    out.push_back(e.get<double>());
  }
  return out;
}

Eigen::Vector2d parsePoint(const json& v, const std::string& path) {
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
    throw BadField{path + ": expected [x, y]"};
  return {v[0].get<double>(), v[1].get<double>()};
}

DynamicsParams parse(const json& j) {
  DynamicsParams p;
  const std::string root = "dynamics";
  if (!j.is_object()) throw BadField{"expected a JSON object"};
  if (j.value("format", std::string()) != "mimic-dynamics")
    throw BadField{"format: expected \"mimic-dynamics\""};
  const json& ver = field(j, "version", root);
  if (!ver.is_number_integer()) throw BadField{"version: expected an integer"};
  p.version = ver.get<int>();
  if (p.version != kDynamicsFormatVersion)
    throw BadField{"version: " + std::to_string(p.version) + " is not supported (expected " +
                   std::to_string(kDynamicsFormatVersion) + ")"};
  p.rateHz = number(j, "rate_hz", root);
  if (p.rateHz < 1 || p.rateHz > 1000) throw BadField{"rate_hz: expected 1..1000"};
  const json& neutral = field(j, "neutral", root);
  if (!neutral.is_array() || neutral.size() != kMarkers)
    throw BadField{"neutral: expected " + std::to_string(kMarkers) + " points"};
  for (int i = 0; i < kMarkers; ++i)
    p.neutral[i] = parsePoint(neutral[i], "neutral[" + std::to_string(i) + "]");

  const json& clusters = field(j, "clusters", root);
  if (!clusters.is_array() || clusters.empty())
    throw BadField{"clusters: expected a non-empty array"};
  for (size_t c = 0; c < clusters.size(); ++c) {
    const std::string path = "clusters[" + std::to_string(c) + "]";
    NoiseCluster nc;
    for (double m : numbers(clusters[c], "markers", path, 0, kMarkers)) {
      if (m < 0 || m >= kMarkers || m != std::floor(m))
        throw BadField{path + ".markers: expected marker indices 0.." +
                       std::to_string(kMarkers - 1)};
      nc.markers.push_back(static_cast<int>(m));
    }
    nc.ar.phi = numbers(clusters[c], "ar_phi", path, 0, 8);
    nc.ar.sigmaW = number(clusters[c], "ar_sigma_w", path);
    if (nc.ar.sigmaW < 0) throw BadField{path + ".ar_sigma_w: must be >= 0"};
    if (!nc.ar.isStationary()) throw BadField{path + ".ar_phi: the AR process is not stationary"};
    p.clusters.push_back(std::move(nc));
  }

  const json& axes = field(j, "axes", root);
  if (!axes.is_array() || axes.empty()) throw BadField{"axes: expected a non-empty array"};
  std::array<int, kMarkers> perMarker{};
  for (size_t a = 0; a < axes.size(); ++a) {
    const std::string path = "axes[" + std::to_string(a) + "]";
    const json& o = axes[a];
    AxisDynamics ad;
    const double marker = number(o, "marker", path);
    if (marker < 0 || marker >= kMarkers || marker != std::floor(marker))
      throw BadField{path + ".marker: expected 0.." + std::to_string(kMarkers - 1)};
    ad.marker = static_cast<int>(marker);
    if (++perMarker[ad.marker] > 2) throw BadField{path + ": marker has more than two axes"};
    ad.direction = parsePoint(field(o, "direction", path), path + ".direction");
    if (ad.direction.norm() < 0.5 || ad.direction.norm() > 2)
      throw BadField{path + ".direction: expected a unit vector"};
    ad.direction.normalize();
    ad.model.alpha = numbers(o, "alpha", path, 0, kMaxModelOrder - 1);
    ad.model.b = numbers(o, "b", path, 1, kMaxModelOrder);
    ad.model.n.scales = numbers(o, "n_scales", path, 0, kMaxBasis - 1);
    ad.model.n.coeffs = numbers(o, "n_coeffs", path, 1, kMaxBasis);
    if (ad.model.n.coeffs.size() != ad.model.n.scales.size() + 1)
      throw BadField{path + ".n_coeffs: expected one more entry than n_scales"};
    double sum = 0;
    for (double c : ad.model.n.coeffs) {
      if (c < 0) throw BadField{path + ".n_coeffs: must be >= 0"};
      sum += c;
    }
    if (std::abs(sum - 1) > 1e-6) throw BadField{path + ".n_coeffs: must sum to 1"};
    for (double s : ad.model.n.scales)
      if (!(s > 0)) throw BadField{path + ".n_scales: must be > 0"};
    const double cluster = number(o, "cluster", path);
    if (cluster < 0 || cluster >= static_cast<double>(p.clusters.size()) ||
        cluster != std::floor(cluster))
      throw BadField{path + ".cluster: expected 0.." + std::to_string(p.clusters.size() - 1)};
    ad.cluster = static_cast<int>(cluster);
    ad.source = o.value("source", std::string("unknown"));
    ad.trainTransitions = o.value("train_transitions", 0);
    ad.medianDurationS = o.value("median_duration_s", 0.4);
    ad.amplitudeScale = o.value("amplitude_scale", 0.0);
    if (!(ad.amplitudeScale >= 0)) throw BadField{path + ".amplitude_scale: must be >= 0"};
    const StabilityReport st = checkStability(ad.model, 1.0);
    if (!st.stable)
      throw BadField{path + ": model is unstable (closed-loop pole radius " +
                     std::to_string(st.closedLoopRadius) + ")"};
    p.axes.push_back(std::move(ad));
  }
  for (size_t a = 1; a < p.axes.size(); ++a)
    if (p.axes[a].marker < p.axes[a - 1].marker)
      throw BadField{"axes[" + std::to_string(a) + "]: axes must be sorted by marker"};
  if (j.contains("noise_amplitude")) {
    const json& f = j["noise_amplitude"];
    p.noiseFit.slope = f.value("slope", 0.0);
    p.noiseFit.intercept = f.value("intercept_iod", 0.0);
    p.noiseFit.correlation = f.value("correlation", 0.0);
    p.noiseFit.tStatistic = f.value("t_statistic", 0.0);
    p.noiseFit.transitions = f.value("transitions", 0);
    p.noiseFit.growsLinearly = f.value("grows_linearly", false);
  }
  if (j.contains("training")) p.training = j["training"];
  return p;
}

}  // namespace

json toJson(const DynamicsParams& p) {
  json j;
  j["format"] = "mimic-dynamics";
  j["version"] = p.version;
  j["rate_hz"] = p.rateHz;
  j["units"] = "iod (inter-ocular distance, eye centre to eye centre)";
  j["model"] =
      "e=(u-y[k-1])(1+n); v=N(e)=c0 e+sum_m c_m e/(1+|e|/s_m); "
      "dy[k]=sum alpha_i dy[k-i]+sum b_j v[k-j]";
  json neutral = json::array();
  for (const auto& q : p.neutral) neutral.push_back(point(q));
  j["neutral"] = neutral;
  json axes = json::array();
  for (const AxisDynamics& a : p.axes) {
    axes.push_back({{"marker", a.marker},
                    {"direction", point(a.direction)},
                    {"alpha", vec(a.model.alpha)},
                    {"b", vec(a.model.b)},
                    {"n_scales", vec(a.model.n.scales)},
                    {"n_coeffs", vec(a.model.n.coeffs)},
                    {"cluster", a.cluster},
                    {"source", a.source},
                    {"train_transitions", a.trainTransitions},
                    {"median_duration_s", a.medianDurationS},
                    {"amplitude_scale", a.amplitudeScale}});
  }
  j["axes"] = axes;
  json clusters = json::array();
  for (const NoiseCluster& c : p.clusters)
    clusters.push_back(
        {{"markers", c.markers}, {"ar_phi", vec(c.ar.phi)}, {"ar_sigma_w", c.ar.sigmaW}});
  j["clusters"] = clusters;
  j["noise_amplitude"] = fitToJson(p.noiseFit);
  j["training"] = p.training;
  return j;
}

core::Result<DynamicsParams> dynamicsFromJson(const json& j, const std::string& source) {
  try {
    return parse(j);
  } catch (const BadField& e) {
    return core::fail(source + ": " + e.message);
  } catch (const json::exception& e) {  // type errors inside value()
    return core::fail(source + ": " + e.what());
  }
}

core::Result<DynamicsParams> loadDynamics(const std::string& path) {
  std::ifstream in(path);
  if (!in) return core::fail(path + ": cannot open dynamics file");
  const json j = json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return core::fail(path + ": not valid JSON");
  return dynamicsFromJson(j, path);
}

core::Result<void> saveDynamics(const DynamicsParams& params, const std::string& path) {
  std::ostringstream out;
  {
    // One line per top-level key and per axis / cluster: diffable and readable, not one number
    // per line as an indented dump would give.
    const json j = toJson(params);
    out << "{\n";
    size_t i = 0;
    for (auto it = j.begin(); it != j.end(); ++it, ++i) {
      out << " " << json(it.key()).dump() << ": ";
      if ((it.key() == "axes" || it.key() == "clusters") && it->is_array()) {
        out << "[\n";
        for (size_t k = 0; k < it->size(); ++k)
          out << "  " << (*it)[k].dump() << (k + 1 < it->size() ? ",\n" : "\n");
        out << " ]";
      } else {
        out << it->dump();
      }
      out << (i + 1 < j.size() ? ",\n" : "\n");
    }
    out << "}\n";
  }
  return core::writeFileAtomic(path, out.view());
}

json summarizeDynamics(const DynamicsParams& p) {
  json s;
  s["version"] = p.version;
  s["rate_hz"] = p.rateHz;
  s["axes"] = p.axes.size();
  int two = 0;
  json markers = json::array();
  for (int m = 0; m < kMarkers; ++m) {
    json axes = json::array();
    for (const AxisDynamics& a : p.axes) {
      if (a.marker != m) continue;
      json settle = json::object();
      for (double amp : {0.02, 0.05, 0.1, 0.2}) {
        char key[16];
        std::snprintf(key, sizeof key, "%.2f", amp);
        settle[key] = settlingSamples(a.model, amp) / p.rateHz;
      }
      const double sup = a.model.n.supremum();
      axes.push_back({{"direction", point(a.direction)},
                      {"a", vec(a.model.a())},
                      {"b", vec(a.model.b)},
                      {"n",
                       {{"scales", vec(a.model.n.scales)},
                        {"coeffs", vec(a.model.n.coeffs)},
                        {"saturation", std::isfinite(sup) ? json(sup) : json(nullptr)}}},
                      {"settling_s_by_amplitude_iod", settle},
                      {"closed_loop_pole_radius", checkStability(a.model, 0.2).closedLoopRadius},
                      {"source", a.source},
                      {"train_transitions", a.trainTransitions},
                      {"amplitude_scale_iod", a.amplitudeScale},
                      {"cluster", a.cluster}});
    }
    if (axes.size() == 2) ++two;
    markers.push_back({{"marker", m}, {"axes", axes}});
  }
  s["markers_with_two_axes"] = two;
  s["markers"] = markers;
  json clusters = json::array();
  for (const NoiseCluster& c : p.clusters) {
    clusters.push_back({{"markers", c.markers},
                        {"ar_phi", vec(c.ar.phi)},
                        {"ar_sigma_w", c.ar.sigmaW},
                        {"noise_std", c.ar.stationaryStd()}});
  }
  s["clusters"] = clusters;
  s["noise_amplitude"] = fitToJson(p.noiseFit);
  if (p.training.contains("recordings")) s["trained_on"] = p.training["recordings"];
  if (p.training.contains("person_adaptation"))
    s["person_adaptation"] = p.training["person_adaptation"];
  return s;
}

core::Result<json> summarizeDynamicsFile(const std::string& path) {
  auto p = loadDynamics(path);
  if (!p) return std::unexpected(p.error());
  json s = summarizeDynamics(*p);
  s["file"] = path;
  return s;
}

DynamicsParams makeGenericDynamics() {
  DynamicsParams p;
  // A rough frontal iBUG-68 face in the canonical frame (eye centres at (+-0.5, 0)).
  auto at = [&](int i, double x, double y) { p.neutral[i] = {x, y}; };
  for (int i = 0; i <= 16; ++i) {  // jaw: lower half ellipse
    const double t = std::numbers::pi * (1.0 - i / 16.0);
    at(i, 0.95 * std::cos(t), 0.1 + 1.1 * std::sin(t));
  }
  for (int i = 0; i < 5; ++i) {
    at(17 + i, -0.85 + 0.17 * i, -0.35 - 0.08 * std::sin(std::numbers::pi * i / 4));
    at(22 + i, 0.17 + 0.17 * i, -0.35 - 0.08 * std::sin(std::numbers::pi * i / 4));
  }
  for (int i = 0; i < 4; ++i) at(27 + i, 0.0, -0.05 + 0.15 * i);
  for (int i = 0; i < 5; ++i) at(31 + i, -0.2 + 0.1 * i, 0.5 + 0.03 * (i == 2));
  const double eye[6][2] = {{-0.2, 0}, {-0.08, -0.06}, {0.08, -0.06},
                            {0.2, 0},  {0.08, 0.05},   {-0.08, 0.05}};
  for (int i = 0; i < 6; ++i) {
    at(36 + i, -0.5 + eye[i][0], eye[i][1]);
    at(42 + i, 0.5 + eye[i][0], eye[i][1]);
  }
  for (int i = 0; i < 12; ++i) {  // outer lip ellipse
    const double t = std::numbers::pi + 2 * std::numbers::pi * i / 12.0;
    at(48 + i, 0.4 * std::cos(t), 0.85 + 0.15 * std::sin(t));
  }
  for (int i = 0; i < 8; ++i) {  // inner lip ellipse
    const double t = std::numbers::pi + 2 * std::numbers::pi * i / 8.0;
    at(60 + i, 0.3 * std::cos(t), 0.85 + 0.05 * std::sin(t));
  }
  HammersteinModel m;
  m.alpha = {0.3};
  m.b = {0.12, 0.06};
  m.n.scales = {0.04, 0.15};
  m.n.coeffs = {0.0, 0.5, 0.5};
  auto region = [](int marker) {
    if (marker <= 16) return 0;  // jaw
    if (marker <= 26) return 1;  // brows
    if (marker <= 35) return 2;  // nose
    if (marker <= 47) return 3;  // eyes
    return 4;                    // mouth
  };
  p.clusters.resize(5);
  for (NoiseCluster& c : p.clusters) c.ar = {{0.5, 0.2, -0.1}, 0.08};
  for (int i = 0; i < kMarkers; ++i) {
    p.clusters[region(i)].markers.push_back(i);
    AxisDynamics a;
    a.marker = i;
    a.model = m;
    a.cluster = region(i);
    a.direction = Eigen::Vector2d::UnitY();
    p.axes.push_back(a);
    if (i >= 48) {
      a.direction = Eigen::Vector2d::UnitX();
      p.axes.push_back(a);
    }
  }
  p.training = {{"generic", true}};
  return p;
}

}  // namespace mimic::avatar
