// Which motion dynamics drive the avatar, and calibrate's adaptation of them to the person
// (issue 4, item 7; avatar/motion/person_adaptation.h).
//
// Choice, first that applies: an explicit --dynamics file; the person model's own dynamics
// (written by `mimic calibrate`); the shipped config/dynamics_default.json; the generic hand-set
// dynamics (with a warning) when that file is missing.
#pragma once

#include <string>

#include "analysis/landmarks/face_observation.h"
#include "analysis/person_model/person_model.h"
#include "avatar/motion/dynamics_params.h"
#include "avatar/motion/landmark_track.h"
#include "core/error.h"

namespace mimic::app {

std::string shippedDynamicsPath();

struct ChosenDynamics {
  avatar::DynamicsParams params;
  std::string source;  // for the log: the file, "person model <video>", or "generic"
};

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
