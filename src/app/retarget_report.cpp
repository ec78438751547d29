#include "app/retarget_report.h"

#include <algorithm>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "avatar/model/default_head.h"

namespace mimic::app {

core::Result<avatar::RetargetMap> defaultHeadRetargetMap(const analysis::PersonModel& m) {
  const avatar::AvatarModel head = avatar::toAvatarModel(avatar::buildDefaultHead());
  auto retargeter = avatar::LandmarkRetargeter::create(head);
  if (!retargeter) return std::unexpected(retargeter.error());
  return avatar::RetargetMap::build(m, analysis::AamModel(m.aam), *retargeter);
}

nlohmann::json describeRetargetMap(const avatar::RetargetMap& map) {
  nlohmann::json curve = nlohmann::json::array();
  for (const avatar::AcdPoint& p : map.acdCurve())
    curve.push_back({{"regressors", p.regressors}, {"mean_acd", p.meanAcd}, {"acd", p.acd}});
  return {{"avatar", "generated default head"},
          {"database_faces", map.databaseSize()},
          {"avatar_modes", map.avatarModes()},
          {"regressors", map.regressors()},
          {"held_out_faces", map.heldOutFaces()},
          {"held_out_rmse", map.heldOutRmse()},
          {"held_out_neutral_rmse", map.heldOutNeutralRmse()},
          {"acd_curve", curve}};
}

cv::Mat acdCurvePlot(const avatar::RetargetMap& map) {
  const cv::Size size(560, 340);
  const int left = 50, right = 20, top = 30, bottom = 45;
  cv::Mat img(size, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto& curve = map.acdCurve();
  const int nMax = std::max<int>(2, static_cast<int>(curve.size()));
  // ACD in [lo, 1]; very negative values (few regressors, many samples) are clipped at lo.
  const double lo = -0.2;
  auto at = [&](int n, double acd) {
    const double x = left + (n - 1) * double(size.width - left - right) / (nMax - 1);
    const double v = std::clamp(acd, lo, 1.0);
    const double y = size.height - bottom - (v - lo) / (1.0 - lo) * (size.height - top - bottom);
    return cv::Point(static_cast<int>(x), static_cast<int>(y));
  };
  const cv::Scalar black(0, 0, 0), grey(190, 190, 190), blue(200, 60, 0), red(0, 0, 210);
  cv::line(img, at(1, lo), at(nMax, lo), black);
  cv::line(img, at(1, lo), at(1, 1.0), black);
  for (double v : {0.0, 0.5, 1.0}) {
    char t[16];
    std::snprintf(t, sizeof t, "%.1f", v);
    cv::putText(img, t, at(1, v) + cv::Point(-40, 5), cv::FONT_HERSHEY_SIMPLEX, 0.4, black);
    cv::line(img, at(1, v), at(nMax, v), cv::Scalar(235, 235, 235));
  }
  for (int n = 1; n <= nMax; n += std::max(1, nMax / 10))
    cv::putText(img, std::to_string(n), at(n, lo) + cv::Point(-4, 18), cv::FONT_HERSHEY_SIMPLEX,
                0.4, black);
  cv::putText(img, "human components used as regressors", {size.width / 2 - 140, size.height - 8},
              cv::FONT_HERSHEY_SIMPLEX, 0.45, black);
  cv::putText(img, "adjusted coefficient of determination (ACD) of A", {left, 18},
              cv::FONT_HERSHEY_SIMPLEX, 0.45, black);
  const size_t regressands = curve.empty() ? 0 : curve.front().acd.size();
  for (size_t k = 0; k < regressands; ++k)
    for (size_t i = 1; i < curve.size(); ++i)
      cv::line(img, at(curve[i - 1].regressors, curve[i - 1].acd[k]),
               at(curve[i].regressors, curve[i].acd[k]), grey, 1, cv::LINE_AA);
  for (size_t i = 1; i < curve.size(); ++i)
    cv::line(img, at(curve[i - 1].regressors, curve[i - 1].meanAcd),
             at(curve[i].regressors, curve[i].meanAcd), blue, 2, cv::LINE_AA);
  const int chosen = map.regressors();
  if (chosen >= 1 && chosen <= static_cast<int>(curve.size())) {
    cv::line(img, at(chosen, lo), at(chosen, 1.0), red, 1, cv::LINE_AA);
    cv::circle(img, at(chosen, curve[chosen - 1].meanAcd), 5, red, cv::FILLED, cv::LINE_AA);
    cv::putText(img, "n = " + std::to_string(chosen), at(chosen, lo) + cv::Point(6, -8),
                cv::FONT_HERSHEY_SIMPLEX, 0.45, red);
  }
  return img;
}

}  // namespace mimic::app
