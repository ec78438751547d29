#include "app/dynamics_plots.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace mimic::avatar {

namespace {

const cv::Scalar kBlue(200, 90, 20), kMagenta(180, 0, 200), kBlack(0, 0, 0), kRed(30, 30, 220),
    kGrey(150, 150, 150), kGreen(40, 150, 40);

// A rectangle of the image with data coordinates.
struct Panel {
  cv::Mat& img;
  cv::Rect box;
  double x0, x1, y0, y1;

  cv::Point at(double x, double y) const {
    const double u = (x - x0) / (x1 - x0), v = (y - y0) / (y1 - y0);
    return {box.x + static_cast<int>(std::lround(u * box.width)),
            box.y + box.height - static_cast<int>(std::lround(v * box.height))};
  }
  void frame(const std::string& title, const std::string& xlabel, const std::string& ylabel) {
    cv::rectangle(img, box, kGrey, 1);
    cv::putText(img, title, {box.x, box.y - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.45, kBlack, 1,
                cv::LINE_AA);
    cv::putText(img, xlabel, {box.x + box.width / 2 - 30, box.y + box.height + 30},
                cv::FONT_HERSHEY_SIMPLEX, 0.4, kBlack, 1, cv::LINE_AA);
    cv::putText(img, ylabel, {box.x - 60, box.y + box.height / 2 - 18}, cv::FONT_HERSHEY_SIMPLEX,
                0.4, kBlack, 1, cv::LINE_AA);
    char buf[32];
    for (int i = 0; i <= 4; ++i) {
      const double x = x0 + (x1 - x0) * i / 4, y = y0 + (y1 - y0) * i / 4;
      std::snprintf(buf, sizeof buf, "%.3g", x);
      cv::putText(img, buf, at(x, y0) + cv::Point(-10, 15), cv::FONT_HERSHEY_SIMPLEX, 0.35, kBlack,
                  1, cv::LINE_AA);
      std::snprintf(buf, sizeof buf, "%.3g", y);
      cv::putText(img, buf, at(x0, y) + cv::Point(-45, 4), cv::FONT_HERSHEY_SIMPLEX, 0.35, kBlack,
                  1, cv::LINE_AA);
    }
  }
  void line(const std::vector<double>& xs, const std::vector<double>& ys, cv::Scalar color,
            int thickness = 2, bool dashed = false) {
    for (size_t i = 1; i < xs.size(); ++i) {
      if (dashed && i % 2) continue;
      if (!std::isfinite(ys[i - 1]) || !std::isfinite(ys[i])) continue;
      cv::line(img, clip(at(xs[i - 1], ys[i - 1])), clip(at(xs[i], ys[i])), color, thickness,
               cv::LINE_AA);
    }
  }
  cv::Point clip(cv::Point p) const {
    return {std::clamp(p.x, box.x, box.x + box.width), std::clamp(p.y, box.y, box.y + box.height)};
  }
};

void legend(cv::Mat& img, cv::Point at,
            const std::vector<std::pair<std::string, cv::Scalar>>& items) {
  for (size_t i = 0; i < items.size(); ++i) {
    const cv::Point p = at + cv::Point(0, 18 * static_cast<int>(i));
    cv::line(img, p, p + cv::Point(25, 0), items[i].second, 2, cv::LINE_AA);
    cv::putText(img, items[i].first, p + cv::Point(32, 4), cv::FONT_HERSHEY_SIMPLEX, 0.4, kBlack, 1,
                cv::LINE_AA);
  }
}

core::Result<std::string> save(const std::string& dir, const char* name, const cv::Mat& img) {
  const std::string path = (std::filesystem::path(dir) / name).string();
  if (!cv::imwrite(path, img)) return core::fail(path + ": cannot write image");
  return path;
}

cv::Mat stepResponses(const EvalResult& eval, double rate) {
  const int cols = 3, rows = std::max(1, static_cast<int>((eval.cases.size() + cols - 1) / cols));
  cv::Mat img(rows * 260 + 60, cols * 330 + 40, CV_8UC3, cv::Scalar::all(255));
  for (size_t i = 0; i < eval.cases.size(); ++i) {
    const EvalCase& c = eval.cases[i];
    const StepRecord& r = c.record;
    std::vector<double> t(r.y.size());
    for (size_t k = 0; k < t.size(); ++k) t[k] = (static_cast<double>(k) - r.switchIndex) / rate;
    double lo = *std::min_element(r.y.begin(), r.y.end()),
           hi = *std::max_element(r.y.begin(), r.y.end());
    for (int m : {0, 1}) {
      lo = std::min(lo, *std::min_element(c.prediction[m].begin(), c.prediction[m].end()));
      hi = std::max(hi, *std::max_element(c.prediction[m].begin(), c.prediction[m].end()));
    }
    const double pad = 0.08 * (hi - lo + 1e-9);
    Panel p{img,
            cv::Rect(70 + static_cast<int>(i % cols) * 330, 40 + static_cast<int>(i / cols) * 260,
                     240, 180),
            t.front(),
            t.back(),
            lo - pad,
            hi + pad};
    // Recording names are cut to fit above a 240 px panel (":test" suffixes dropped).
    std::string name = c.recording.substr(0, c.recording.find(':'));
    if (name.size() > 12) name = name.substr(0, 11) + ".";
    char title[96];
    std::snprintf(title, sizeof title, "%s m%d  H %.2f / ARX %.2f", name.c_str(), c.marker,
                  c.error[0], c.error[1]);
    p.frame(title, "time (s)", "iod");
    std::vector<double> target(r.u.begin(), r.u.end());
    p.line(t, target, kRed, 1, true);
    p.line(t, r.y, kBlue, 2);
    p.line(t, c.prediction[1], kBlack, 1, true);
    p.line(t, c.prediction[0], kMagenta, 2);
  }
  legend(img, {20, img.rows - 14 - 18 * 3},
         {{"recorded", kBlue},
          {"Hammerstein", kMagenta},
          {"linear ARX", kBlack},
          {"command (target)", kRed}});
  return img;
}

cv::Mat noiseVsAmplitude(const VariabilityData& v, const NoiseAmplitudeFit& fit) {
  cv::Mat img(460, 620, CV_8UC3, cv::Scalar::all(255));
  double xmax = 1e-6, ymax = 1e-6;
  for (size_t i = 0; i < v.amplitude.size(); ++i) {
    xmax = std::max(xmax, v.amplitude[i]);
    ymax = std::max(ymax, v.stdDelta[i]);
  }
  // Robust vertical range: the 98th percentile, outliers drawn on the border.
  std::vector<double> s = v.stdDelta;
  if (!s.empty()) {
    std::sort(s.begin(), s.end());
    ymax = std::max(1e-6, 1.2 * s[static_cast<size_t>(0.98 * (s.size() - 1))]);
  }
  Panel p{img, cv::Rect(90, 50, 480, 330), 0, 1.05 * xmax, 0, ymax};
  char title[128];
  std::snprintf(title, sizeof title, "command noise std vs amplitude: slope %.3f, r %.2f, n %d",
                fit.slope, fit.correlation, fit.transitions);
  p.frame(title, "command amplitude |u - y0| (iod)", "std");
  for (size_t i = 0; i < v.amplitude.size(); ++i)
    cv::circle(img, p.clip(p.at(v.amplitude[i], v.stdDelta[i])), 2, kBlue, -1, cv::LINE_AA);
  p.line({0, 1.05 * xmax}, {fit.intercept, fit.intercept + fit.slope * 1.05 * xmax}, kRed, 2);
  return img;
}

cv::Mat noiseClusters(const DynamicsParams& params) {
  cv::Mat img(520, 520, CV_8UC3, cv::Scalar::all(255));
  double xmin = 1e9, xmax = -1e9, ymin = 1e9, ymax = -1e9;
  for (const auto& q : params.neutral) {
    xmin = std::min(xmin, q.x());
    xmax = std::max(xmax, q.x());
    ymin = std::min(ymin, q.y());
    ymax = std::max(ymax, q.y());
  }
  const double span = std::max(xmax - xmin, ymax - ymin) * 1.1 + 1e-9;
  const double cx = 0.5 * (xmin + xmax), cy = 0.5 * (ymin + ymax);
  auto at = [&](const Eigen::Vector2d& q) {
    return cv::Point(static_cast<int>(260 + (q.x() - cx) / span * 440),
                     static_cast<int>(270 + (q.y() - cy) / span * 440));  // image y down
  };
  static const cv::Scalar palette[] = {{200, 90, 20},  {40, 150, 40}, {30, 30, 220}, {180, 0, 200},
                                       {0, 160, 220},  {120, 120, 0}, {90, 60, 160}, {0, 100, 100},
                                       {160, 160, 60}, {60, 60, 60}};
  std::vector<int> clusterOf(kMarkers, 0);
  for (const AxisDynamics& a : params.axes) clusterOf[a.marker] = a.cluster;
  for (const AxisDynamics& a : params.axes) {
    const cv::Point p = at(params.neutral[a.marker]);
    cv::line(img, p, at(params.neutral[a.marker] + 0.08 * a.direction), kGrey, 1, cv::LINE_AA);
  }
  for (int m = 0; m < kMarkers; ++m)
    cv::circle(img, at(params.neutral[m]), 6, palette[clusterOf[m] % 10], -1, cv::LINE_AA);
  char title[64];
  std::snprintf(title, sizeof title, "noise clusters (k = %zu); grey: marker axes",
                params.clusters.size());
  cv::putText(img, title, {20, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.5, kBlack, 1, cv::LINE_AA);
  return img;
}

cv::Mat amplitudeSettling(const DynamicsParams& params) {
  // The axis with the most training transitions (its own model).
  const AxisDynamics* best = &params.axes.front();
  for (const AxisDynamics& a : params.axes)
    if (a.trainTransitions > best->trainTransitions) best = &a;
  cv::Mat img(440, 620, CV_8UC3, cv::Scalar::all(255));
  const int n = 40;
  Panel p{img, cv::Rect(90, 50, 480, 310), 0, n / params.rateHz, 0, 1.2};
  char title[96];
  std::snprintf(title, sizeof title, "marker %d (%s): step responses / amplitude", best->marker,
                best->source.c_str());
  p.frame(title, "time (s)", "y / amplitude");
  const double amps[] = {0.02, 0.05, 0.1, 0.2};
  const cv::Scalar colors[] = {kBlue, kGreen, kMagenta, kRed};
  std::vector<std::pair<std::string, cv::Scalar>> items;
  for (int i = 0; i < 4; ++i) {
    std::vector<double> u(n, amps[i]), y(n, 0.0), out(n), t(n), norm(n);
    u[0] = 0;
    simulateClosedLoop(best->model, u, y, 1, out);
    for (int k = 0; k < n; ++k) {
      t[k] = k / params.rateHz;
      norm[k] = out[k] / amps[i];
    }
    p.line(t, norm, colors[i], 2);
    char label[64];
    std::snprintf(label, sizeof label, "%.2f iod: settles in %.2f s", amps[i],
                  settlingSamples(best->model, amps[i]) / params.rateHz);
    items.push_back({label, colors[i]});
  }
  legend(img, {330, 290}, items);
  return img;
}

}  // namespace

core::Result<std::vector<std::string>> writeDynamicsPlots(const std::string& dir,
                                                          const EvalResult& eval,
                                                          const DynamicsParams& params,
                                                          const VariabilityData& variability) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return core::fail(dir + ": cannot create plot directory: " + ec.message());
  std::vector<std::string> written;
  const std::pair<const char*, cv::Mat> figures[] = {
      {"step_responses.png", stepResponses(eval, params.rateHz)},
      {"noise_vs_amplitude.png", noiseVsAmplitude(variability, params.noiseFit)},
      {"noise_clusters.png", noiseClusters(params)},
      {"amplitude_settling.png", amplitudeSettling(params)}};
  for (const auto& [name, img] : figures) {
    auto path = save(dir, name, img);
    if (!path) return std::unexpected(path.error());
    written.push_back(*path);
  }
  return written;
}

}  // namespace mimic::avatar
