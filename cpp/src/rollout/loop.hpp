// Private: the rollout loop shared by simulate() and the population cost, on inputs already validated.
#pragma once

#include "fpid/rollout/rollout.hpp"

namespace fpid::detail {

SimResult run_rollout(const Reference& ref, Controller& ctrl, const RobotParams& robot, const Pose& initial,
                      const Disturbance& dist, const SimOptions& opt);

}  // namespace fpid::detail
