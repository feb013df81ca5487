// `pcc-plan check-arm ARM.yaml`: validates an arm file (docs/arm_format.md) and prints what
// follows from it: reach, degrees of redundancy per task kind, VSA ranges, the runtime's
// settings and whether its CAN traffic fits classic CAN at the tick rate or needs CAN FD.
#pragma once

#include <nlohmann/json.hpp>

#include "model/arm_file.h"

namespace pcc {

// A CAN set-up fits when its worst-case bus load is at most this (docs/can.md "Nodes and modes").
constexpr double kCanLoadBudget = 0.7;

// What check-arm derives from an arm file at a tick rate, as the summary's JSON.
nlohmann::json DeriveArm(const ArmFile& f, double rate_hz);

// The report in lines of text.
std::string DescribeArm(const nlohmann::json& d);

// argv[1] is "check-arm". Returns the exit status; throws InputError on bad input.
int RunCheckArm(int argc, char** argv);

}  // namespace pcc
