// Global planning for 3R-VSA particle tasks over the roadmap of the psi chart: the bb-algorithm
// of global/route_planner.h with corridors of psi intervals, seeds over psi cells and crossed
// singular points pinned to their coregular self-motions (4.11)-(4.13).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "global/roadmap_3r.h"
#include "global/route_planner.h"
#include "local/path_deformation.h"

namespace pcc {

// The stations of a route: the slices of its regions, edge by edge, and its singular crossings.
bool RouteCorridor(const Roadmap& rm, const std::vector<int>& route, std::vector<RouteStation>* stations,
                   std::string* why);

// Configuration at the singular point of a coregular value with the compliance of the
// coregular self-motion (4.11)-(4.13) at psi_c in [psi_c_min, psi_c_max].
bool CoregularConfiguration(const Surface3R& s, const CoregularValue& c, double psi_c, VectorXd* q);

// The coregular self-motion as a self-motion path (arc length in the W-norm, 0 at psi_c0): the
// kinematic configuration stays singular while the compliance of the aligned joints trades.
SelfMotionPath CoregularSelfMotion(const Surface3R& s, const VelocitySolver& solver, const CoregularValue& c,
                                   double psi_c0);

// The node of a crossed singular point for a path through configuration q there: q's point of the
// coregular self-motion, with q's joint-angle windings.
bool CrossingNode(const Surface3R& s, const VelocitySolver& solver, const CoregularValue& c, const VectorXd& q,
                  PinnedNode* pin);

// Seed over stations [first, last] of a corridor: a shortest path over a grid of states (psi
// cells of each slice, psi_c cells of each singular point) with the transition cost
// 1/2 |phi_b - phi_a|^2 / (t_b - t_a), i.e. (4.19) for piecewise linear actuator motion.
// `periodic`: the last station holds the state of the first. Crossed singular points come back
// as pinned nodes on their coregular self-motions, at the psi_c the seed chose.
bool SeedCorridor(const Surface3R& s, const VelocitySolver& solver, const Roadmap& rm,
                  const std::vector<RouteStation>& stations, int first, int last, bool periodic, int cells,
                  CorridorSeed* seed, std::string* why);

// Does `path` stay in the corridor's regions (stations [first, last] inside its time range)?
// Deformation moves nodes only along their self-motions, but the spline between them could jump a
// gap into another class; `t_out` gets the first slice where it is outside.
bool InCorridor(const std::vector<PathSample>& path, const std::vector<RouteStation>& stations, int first, int last,
                double* t_out);

// The bb-algorithm over the routes of the chart roadmap `rm`.
GlobalResult PlanGlobal3R(const Model& model, const TaskSpec& spec, const Roadmap& rm, const GlobalOptions& opt,
                          const std::function<void(const std::string&, int, int)>& progress = nullptr);

}  // namespace pcc
