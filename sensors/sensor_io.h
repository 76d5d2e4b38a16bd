#pragma once
/// @file
/// What each member of the sensor seam (sensors/sensor.h) puts into a run directory (docs/dataset.md): its
/// records under sensors/<name>/, its truth under truth/, and its belief in calib/nominal.json (the nominal
/// mount and the 1σ figures a filter should assume; a simulated misalignment is not there).

#include <string>
#include <vector>

#include "sensors/sensor.h"
#include "sim/records.h"
#include "sim/run_directory.h"

namespace seatwin::sensors {

/// Adds the model's nominal mount (`X_BS[name]`), its noise figures (`noise[name]`) and, for the
/// multibeam, the assumed sound speed.
void AddBelief(const SensorModel& model, sim::NominalCalibration* calib);

/// Writes the sensor's records and truth into the run; appends the files written to `streams` (in the
/// order written). Bulk streams (pings, laser stripes) go straight to their files.
void WriteStreams(const SensorModel& model, const SensorLog& log, const sim::RunDirectory& run,
                  std::vector<std::string>* streams);

}  // namespace seatwin::sensors
