// The task file: YAML description of the arm, the task path, the redundancy criterion, the
// initial configuration and execution settings. Schema: docs/task_format.md.
#pragma once

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "model/environment.h"
#include "model/model.h"
#include "model/task_path.h"

namespace YAML {
class Node;
}

namespace pcc {

// The arm as a task file's `arm:` section describes it (and an arm file's, model/arm_file.h).
struct ArmSpec {
  std::string name = "arm";
  pcc_arm_t arm{};        // not yet through pcc_arm_init (Model does that)
  VectorXd transmission;  // per joint, 1 unless given (kinematic-only arms)
};

// Parses an `arm:` mapping; messages name the keys as "arm.links[1].length: ...". Without a vsa
// key a kinematic-only arm gets a default VSA (the core validates one). Throws InputError.
ArmSpec ParseArm(const YAML::Node& n, bool kinematic_only);

struct InitialSpec {
  enum class Mode { kNone, kAnalytic3R, kExplicit };
  Mode mode = Mode::kNone;
  double psi = 0.0;        // end-effector orientation, rad (analytic 3R)
  bool elbow_up = true;    // elbow-up is q_p2 < 0
  VectorXd q0;             // explicit start, q order, rad; projected onto x(0)
  std::vector<int> hold;   // 0-based indices into q held fixed during the projection
};

struct ExecutionSpec {
  double duration_s = 10.0;  // wall time for t in [0, 1] at full speed (one turn)
  double rate_hz = 1000.0;   // runtime tick rate = plan sample rate
  int turns = 1;             // passes t = 0 -> 1 played in a row (periodic tasks only, else 1)
  double ramp_s = 0.0;       // seconds to speed up from rest and to slow down to rest (time_law.h)
  // joint rate bounds the plan is checked against (the runtime's, arm_format.md): |dq_p/dt| in
  // rad/s, |dq_c/dt| in 1/s; infinite: no check
  double angle_rate = INFINITY;
  double compliance_rate = INFINITY;
};

struct IntegratorSpec {
  double step_tol = 1e-7;    // local error bound of the adaptive step, per coordinate
  double task_tol = 1e-10;   // Newton stops when |f(q) - x(t)| is below this
  double cond_max = 1e8;     // total Jacobian condition number treated as singular
  double dt_max = 2e-3;      // largest step in normalized time
  double dt_min = 1e-11;     // a step this small means the path cannot advance
};

// Boundary condition of path optimization (thesis sec. 3.6): free ends, fixed start, or a
// periodic path (equal start and end configuration and slope).
enum class Boundary { kFree, kFixedStart, kPeriodic };

struct TaskSpec {
  std::string file;
  std::string name;
  std::string arm_name;
  pcc_arm_t arm{};
  std::string arm_file;  // `arm: {file: PATH}`: the arm file it came from; empty when inline
  int m_p = 2;
  bool kinematic_only = false;  // coordinates particle-kinematic / general-kinematic: no compliance
  VectorXd transmission;        // per joint, phi_i = rho_i q_i (kinematic-only arms)
  std::unique_ptr<TaskPath> path;
  Criterion criterion = Criterion::kActuator;
  Boundary boundary = Boundary::kFree;
  VectorXd diagonal_weights;  // kDiagonal only
  InitialSpec initial;
  ExecutionSpec execution;
  IntegratorSpec integrator;
  Environment environment;       // `environment:` of the task file, or pcc-plan --env
  std::string environment_file;  // where it came from; empty when inline or absent
};

// A number, or "[-][k][*]pi[/d]" (pi/2, -3*pi/4, 2pi). False if `text` is neither or not finite.
bool ParseNumber(const std::string& text, double* value);

// The model the spec describes (throws InputError for an invalid arm).
Model MakeModel(const TaskSpec& spec);

// Checks the execution settings against each other and the boundary condition, after any
// command-line overrides; `turns_key` and `ramp_key` name the source of those values in messages.
// Throws InputError("KEY: expected ..., got ...").
void CheckExecution(const TaskSpec& spec, const std::string& turns_key = "execution.turns",
                    const std::string& ramp_key = "execution.ramp_s");

// Replaces the task's environment by the file's (pcc-plan --env); throws InputError("FILE: ...").
void SetEnvironmentFile(TaskSpec* spec, const std::string& path);

// Parses and validates a task file; throws InputError("FILE: where: what") on any problem.
TaskSpec LoadTaskFile(const std::string& path);
// Same from YAML text (tests); `origin` names it in messages.
TaskSpec ParseTaskText(const std::string& text, const std::string& origin);

}  // namespace pcc
