// Conversions shared by the robot, control and rollout bindings.
#pragma once

#include <string>

#include "common.hpp"
#include "fpid/control/controllers.hpp"
#include "fpid/plant/robot.hpp"

namespace fpid_py {

inline const std::pair<const char*, fpid::WheelSign> kWheelSign[] = {{"left_minus_right", fpid::WheelSign::left_minus_right},
                                                                      {"standard", fpid::WheelSign::standard}};
inline const std::pair<const char*, fpid::Integration> kIntegration[] = {{"heading_first", fpid::Integration::heading_first},
                                                                         {"euler", fpid::Integration::euler},
                                                                         {"exact", fpid::Integration::exact}};
inline const std::pair<const char*, fpid::ErrorFrame> kErrorFrame[] = {{"robot", fpid::ErrorFrame::robot},
                                                                        {"global", fpid::ErrorFrame::global}};

// A finite (x, y, theta) from any 3-element sequence; ValueError naming `name` otherwise.
fpid::Pose pose_from(const py::handle& obj, const char* name);

}  // namespace fpid_py
