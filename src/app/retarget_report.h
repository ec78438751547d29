// The retargeting part of the calibration report (thesis 4.2.2, Figure 4.3): the avatar
// expression space and map A built for the person model and the generated default head.
//
//   calibration.json "retargeting": {"avatar", "database_faces", "avatar_modes", "regressors",
//                    "held_out_faces", "held_out_rmse", "held_out_neutral_rmse",
//                    "acd_curve": [{"regressors", "mean_acd", "acd": [per regressand]}]}
//   acd_curve.png    the ACD of each regressand (thin, grey) and their variance-weighted mean
//                    (thick, blue) against the number of human components used as regressors;
//                    the chosen number marked in red
// Pure functions; the caller writes the files.
#pragma once

#include <nlohmann/json.hpp>
#include <opencv2/core/mat.hpp>

#include "analysis/person_model/person_model.h"
#include "avatar/retarget/retarget_map.h"
#include "core/error.h"

namespace mimic::app {

// The default head's map for `m` (fails like RetargetMap::build).
core::Result<avatar::RetargetMap> defaultHeadRetargetMap(const analysis::PersonModel& m);

nlohmann::json describeRetargetMap(const avatar::RetargetMap& map);
cv::Mat acdCurvePlot(const avatar::RetargetMap& map);

}  // namespace mimic::app
