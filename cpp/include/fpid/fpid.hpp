// The whole fpid C++ library in one include, in data-flow order:
//   fuzzy/     fuzzy sets, specs, the compiled inference engines (type-1, interval type-2), ready-made systems
//   plant/     the differential-drive robot (kinematics, actuation chain, noise)
//   control/   tracking controllers (fuzzy PI+PD, linear PID, Kanayama)
//   rollout/   closed-loop simulation, tracking metrics, the population cost of a tuning
//   optimize/  population optimizers (firefly, PSO) on one shared driver, test functions
//   util/      the C library's elementwise math and the static thread partition
#pragma once

#include "fpid/fuzzy/membership.hpp"
#include "fpid/fuzzy/spec.hpp"
#include "fpid/fuzzy/flc.hpp"
#include "fpid/fuzzy/engine.hpp"
#include "fpid/fuzzy/type2.hpp"
#include "fpid/fuzzy/presets.hpp"
#include "fpid/plant/robot.hpp"
#include "fpid/control/controllers.hpp"
#include "fpid/rollout/metrics.hpp"
#include "fpid/rollout/rollout.hpp"
#include "fpid/rollout/population.hpp"
#include "fpid/rollout/batch.hpp"
#include "fpid/optimize/objective.hpp"
#include "fpid/optimize/firefly.hpp"
#include "fpid/optimize/pso.hpp"
#include "fpid/optimize/testfunctions.hpp"
#include "fpid/util/libm.hpp"
#include "fpid/util/parallel.hpp"
