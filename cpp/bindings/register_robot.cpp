#include "common.hpp"
#include "fpid/plant/robot.hpp"
#include "robot_common.hpp"

namespace py = pybind11;
using fpid_py::Array;

namespace fpid_py {

fpid::Pose pose_from(const py::handle& obj, const char* name) {
    Array a = finite_array(obj, name);
    if (a.ndim() != 1 || a.shape(0) != 3)
        throw py::value_error(std::string(name) + " must be (x, y, theta), got an array of shape " + shape_str(a));
    return {a.data()[0], a.data()[1], a.data()[2]};
}

}  // namespace fpid_py

void register_robot(py::module_& m) {
    using fpid::RobotParams;
    py::class_<RobotParams> rp(m, "RobotParams");
    rp.def(py::init<>())
        .def_readwrite("dt", &RobotParams::dt)
        .def_readwrite("half_track", &RobotParams::half_track)
        .def_readwrite("wheel_radius", &RobotParams::wheel_radius)
        .def_property(
            "wheel_sign", [](const RobotParams& p) { return std::string(fpid::to_string(p.wheel_sign)); },
            [](RobotParams& p, const std::string& v) {
                p.wheel_sign = fpid_py::parse_enum(v, fpid_py::kWheelSign, "wheel_sign");
            })
        .def_property(
            "integration", [](const RobotParams& p) { return std::string(fpid::to_string(p.integration)); },
            [](RobotParams& p, const std::string& v) {
                p.integration = fpid_py::parse_enum(v, fpid_py::kIntegration, "integration");
            })
        .def_readwrite("wheel_speed_limit", &RobotParams::wheel_speed_limit)
        .def_readwrite("wheel_accel_limit", &RobotParams::wheel_accel_limit)
        .def_readwrite("delay_steps", &RobotParams::delay_steps)
        .def_readwrite("slip_left", &RobotParams::slip_left)
        .def_readwrite("slip_right", &RobotParams::slip_right)
        .def_readwrite("radius_scale_left", &RobotParams::radius_scale_left)
        .def_readwrite("radius_scale_right", &RobotParams::radius_scale_right)
        .def_readwrite("half_track_scale", &RobotParams::half_track_scale)
        .def_readwrite("noise_std_x", &RobotParams::noise_std_x)
        .def_readwrite("noise_std_y", &RobotParams::noise_std_y)
        .def_readwrite("noise_std_theta", &RobotParams::noise_std_theta)
        .def_readwrite("noise_seed", &RobotParams::noise_seed)
        .def("validate", [](const RobotParams& p) { fpid::validate(p); });

    // The readings' names in the core's order: the Python layer checks and lists them from here.
    py::list integrations;
    for (const auto& e : fpid_py::kIntegration) integrations.append(e.first);
    m.attr("INTEGRATIONS") = py::tuple(integrations);

    m.def(
        "robot_step",
        [](const RobotParams& p, const py::handle& pose, double v_left, double v_right) {
            fpid::validate(p);
            const fpid::Pose q = fpid_py::pose_from(pose, "pose");
            if (!std::isfinite(v_left) || !std::isfinite(v_right))
                throw py::value_error("wheel speeds must be finite, got (" + std::to_string(v_left) + ", " +
                                      std::to_string(v_right) + ")");
            const fpid::Pose r = fpid::integrate(q, {v_left, v_right}, p);
            Array out(3);
            out.mutable_data()[0] = r.x;
            out.mutable_data()[1] = r.y;
            out.mutable_data()[2] = r.theta;
            return out;
        },
        py::arg("params"), py::arg("pose"), py::arg("v_left"), py::arg("v_right"));

    m.def(
        "wrap_angle",
        [](const py::handle& a) {
            Array x = Array::ensure(a);
            if (!x) throw py::type_error("angle must be an array of numbers");
            Array y(x.request().shape);
            for (py::ssize_t i = 0; i < x.size(); ++i) y.mutable_data()[i] = fpid::wrap_angle(x.data()[i]);
            return y;
        },
        py::arg("angle"));
}
