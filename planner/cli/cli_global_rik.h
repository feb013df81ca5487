// pcc-plan global for kinematic-only 3R particle tasks (closed self-motion manifolds): the
// bifurcation-branch algorithm, and the multi-start baseline beside it when asked.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>

#include "cli/cli_args.h"
#include "local/instantaneous.h"
#include "model/initial_config.h"
#include "model/task_file.h"

namespace pcc {

// --all-classes deforms every class: refused above this many.
constexpr uint64_t kMaxAllClasses = 100000;

// The certificate of a global run in the summary (every global mode): `certified`,
// `classes_deformed`, `classes_culled_by_bound`, `best_bound_gap` (null without a result).
void NoteCertificate(bool certified, uint64_t deformed, uint64_t culled, double gap, nlohmann::json* j);

// Fills the result path, the start it used and the summary entries; `q0` is the task file's
// start (the multistart baseline spreads its starts over its self-motion).
void RunGlobalRik(const Args& args, const TaskSpec& spec, const Model& model, const VectorXd& q0,
                  PathResult* path, InitialResult* init, nlohmann::json* extra);

}  // namespace pcc
