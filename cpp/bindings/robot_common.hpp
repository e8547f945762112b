// Conversions shared by the robot, control and rollout bindings.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "common.hpp"
#include "fpid/control/controllers.hpp"
#include "fpid/plant/robot.hpp"

namespace fpid_py {

inline const std::pair<const char*, fpid::WheelSign> kWheelSign[] = {{"left_minus_right", fpid::WheelSign::left_minus_right},
                                                                      {"standard", fpid::WheelSign::standard}};
inline const std::pair<const char*, fpid::Integration> kIntegration[] = {{"heading_first", fpid::Integration::heading_first},
                                                                         {"euler", fpid::Integration::euler},
                                                                         {"exact", fpid::Integration::exact}};
inline const std::pair<const char*, fpid::AntiWindup> kAntiWindup[] = {{"none", fpid::AntiWindup::none},
                                                                        {"clamping", fpid::AntiWindup::clamping},
                                                                        {"back_calculation", fpid::AntiWindup::back_calculation}};
inline const std::pair<const char*, fpid::ErrorFrame> kErrorFrame[] = {{"robot", fpid::ErrorFrame::robot},
                                                                        {"global", fpid::ErrorFrame::global}};

// The rollout holds delay_steps commands in flight, and with a delay of the run's N steps or more no command ever
// reaches the wheels: such a delay is refused where the run's length is known (10^9 was a std::bad_alloc).
inline void check_delay(const fpid::RobotParams& robot, std::size_t samples, const std::string& where) {
    const std::size_t steps = samples > 0 ? samples - 1 : 0;
    if (robot.delay_steps > 0 && static_cast<std::size_t>(robot.delay_steps) >= steps)
        throw py::value_error(where + ".delay_steps = " + std::to_string(robot.delay_steps) +
                              " is not shorter than the run's " + std::to_string(steps) +
                              " steps: no command would reach the wheels");
}

// A finite (x, y, theta) from any 3-element sequence; ValueError naming `name` otherwise.
fpid::Pose pose_from(const py::handle& obj, const char* name);

// The LoopOptions of the keywords anti_windup, tracking_time, lateral_gain, kanayama_base (None or the three
// gains kx, ky, ktheta), observer_gain, observer_lead; ValueError naming the bad one.
inline fpid::LoopOptions loop_options(const std::string& anti_windup, double tracking_time, double lateral_gain,
                                      const std::optional<std::vector<double>>& kanayama_base, double observer_gain,
                                      bool observer_lead) {
    fpid::LoopOptions o;
    o.observer_gain = observer_gain;
    o.observer_lead = observer_lead;
    o.anti_windup = parse_enum(anti_windup, kAntiWindup, "anti_windup");
    o.tracking_time = tracking_time;
    o.lateral_gain = lateral_gain;
    if (kanayama_base) {
        if (kanayama_base->size() != 3)
            throw pybind11::value_error("kanayama_base must be None or 3 gains (kx, ky, ktheta), got " +
                                        std::to_string(kanayama_base->size()));
        o.kanayama_base = true;
        for (int i = 0; i < 3; ++i) o.base_gains[i] = (*kanayama_base)[i];
    }
    fpid::validate(o);
    return o;
}

// The kanayama_base keyword of a controller's options: None or (kx, ky, ktheta).
inline pybind11::object kanayama_base_of(const fpid::LoopOptions& o) {
    if (!o.kanayama_base) return pybind11::none();
    return pybind11::make_tuple(o.base_gains[0], o.base_gains[1], o.base_gains[2]);
}

}  // namespace fpid_py
