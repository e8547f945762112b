// Private: the rollout loop shared by simulate() and the population cost, on inputs already validated.
#pragma once

#include <cstddef>
#include <vector>

#include "fpid/rollout/rollout.hpp"

namespace fpid::detail {

// One rollout advanced a sample at a time, so that many of them can step together with their controllers'
// inferences batched (rollout/lockstep.cpp) and give, each, the bits run_rollout gives it. Per sample k:
// measure() once, the controller's command for input(), then apply() it; done() after the last sample or on
// divergence. The controller is the caller's: it must be set up on this robot and reset before the first sample.
class Rollout {
public:
    Rollout(const Reference& ref, const RobotParams& robot, const Pose& initial, const Disturbance& dist,
            const SimOptions& opt);

    bool done() const { return done_; }
    // The pose the controller sees at this sample (noise drawn here, in a fixed order) and the reference at t_k.
    const ControlInput& measure();
    const ControlInput& input() const { return in_; }
    void apply(const WheelSpeeds& cmd);
    SimResult finish();

private:
    const Reference* ref_;
    const RobotParams* robot_;
    const Disturbance* dist_;
    const SimOptions* opt_;
    std::size_t N_, delay_, k_ = 0;
    std::vector<WheelSpeeds> pending_;  // ring buffer of commands not yet applied; zeros = at rest
    WheelSpeeds motor_;                 // the speeds the motors hold; the robot starts at rest
    NormalRng rng_;
    MetricsAccumulator acc_;
    Pose pose_;
    ControlInput in_;
    bool diverged_, done_;
    SimResult res_;
};

// Binds the controller to the robot's dt and geometry and clears its state: what every rollout starts with.
void prepare(Controller& ctrl, const RobotParams& robot);

SimResult run_rollout(const Reference& ref, Controller& ctrl, const RobotParams& robot, const Pose& initial,
                      const Disturbance& dist, const SimOptions& opt);

}  // namespace fpid::detail
