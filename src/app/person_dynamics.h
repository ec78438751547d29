// Which motion dynamics drive the avatar, and calibrate's adaptation of them to the person
// (issue 4, item 7; avatar/learning/person_adaptation.h).
//
// The choice of dynamics itself is the avatar rig's (avatar/drive/dynamics_choice.h); here it is
// bound to this build's shipped file.
#pragma once

#include <string>

#include "analysis/landmarks/face_observation.h"
#include "analysis/person_model/person_model.h"
#include "avatar/learning/landmark_track.h"
#include "avatar/drive/dynamics_choice.h"
#include "avatar/motion/dynamics_params.h"
#include "core/error.h"

namespace mimic::app {

std::string shippedDynamicsPath();

using ChosenDynamics = avatar::ChosenDynamics;

// avatar::chooseDynamics with shippedDynamicsPath().
core::Result<ChosenDynamics> chooseDynamics(const std::string& explicitPath,
                                            const analysis::PersonModel* person);

// Appends one tracked (or lost) frame to a track, for calibrate's adaptation.
void appendObservation(avatar::LandmarkTrack& track, const analysis::FaceObservation& obs);

struct PersonDynamics {
  std::string json;         // the mimic-dynamics document for PersonModel::motionDynamics
  nlohmann::json report;    // what was measured (person_adaptation)
};

// The dynamics at path (empty: the shipped ones), if they can be adapted: readable, valid, with
// amplitude scales (errors name the file). calibrate loads them before its long tracking pass.
core::Result<ChosenDynamics> loadAdaptableDynamics(const std::string& path);

// base adapted to the person's amplitude scales measured on their calibration track. Fails when
// the track cannot be aligned or has too few transitions.
core::Result<PersonDynamics> adaptDynamicsForPerson(const avatar::LandmarkTrack& track,
                                                    const ChosenDynamics& base);

}  // namespace mimic::app
