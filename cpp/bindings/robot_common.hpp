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

// The LoopOptions of a six-loop controller's keywords (the keys of Python's control.base.LOOP_DEFAULTS):
// anti_windup, tracking_time, lateral_gain, kanayama_base (None or the gains kx, ky, ktheta), observer_gain,
// observer_lead, integral_leak, integral_band. Missing keys keep the paper's values; TypeError for an unknown
// key or a value of the wrong type, ValueError naming a bad value. One list of keys, here and in loop_dict.
inline fpid::LoopOptions loop_options(const pybind11::kwargs& kw) {
    namespace py = pybind11;
    fpid::LoopOptions o;
    for (const auto& item : kw) {
        const std::string key = py::cast<std::string>(item.first);
        const py::handle v = item.second;
        try {
            if (key == "anti_windup") o.anti_windup = parse_enum(py::cast<std::string>(v), kAntiWindup, "anti_windup");
            else if (key == "tracking_time") o.tracking_time = py::cast<double>(v);
            else if (key == "lateral_gain") o.lateral_gain = py::cast<double>(v);
            else if (key == "observer_gain") o.observer_gain = py::cast<double>(v);
            else if (key == "observer_lead") o.observer_lead = py::cast<bool>(v);
            else if (key == "integral_leak") o.integral_leak = py::cast<double>(v);
            else if (key == "integral_band") o.integral_band = py::cast<double>(v);
            else if (key == "kanayama_base") {
                if (v.is_none()) continue;
                const auto g = py::cast<std::vector<double>>(v);
                if (g.size() != 3)
                    throw py::value_error("kanayama_base must be None or 3 gains (kx, ky, ktheta), got " +
                                          std::to_string(g.size()));
                o.kanayama_base = true;
                for (int i = 0; i < 3; ++i) o.base_gains[i] = g[i];
            } else {
                throw py::type_error("unexpected keyword argument '" + key + "'");
            }
        } catch (const py::cast_error&) {
            throw py::type_error(key + " has the wrong type: " + py::str(py::type::of(v)).cast<std::string>());
        }
    }
    fpid::validate(o);
    return o;
}

// A controller's LoopOptions as the keywords loop_options reads.
inline pybind11::dict loop_dict(const fpid::LoopOptions& o) {
    namespace py = pybind11;
    py::dict d;
    d["anti_windup"] = std::string(fpid::to_string(o.anti_windup));
    d["tracking_time"] = o.tracking_time;
    d["lateral_gain"] = o.lateral_gain;
    d["kanayama_base"] = o.kanayama_base ? py::object(py::make_tuple(o.base_gains[0], o.base_gains[1], o.base_gains[2]))
                                         : py::object(py::none());
    d["observer_gain"] = o.observer_gain;
    d["observer_lead"] = o.observer_lead;
    d["integral_leak"] = o.integral_leak;
    d["integral_band"] = o.integral_band;
    return d;
}

}  // namespace fpid_py
