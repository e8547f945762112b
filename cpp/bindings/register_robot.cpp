#include "common.hpp"
#include "fpid/plant/robot.hpp"
#include "robot_common.hpp"

namespace py = pybind11;
using fpid_py::Array;
using fpid::RobotParams;

namespace fpid_py {

fpid::Pose pose_from(const py::handle& obj, const char* name) {
    Array a = finite_array(obj, name);
    if (a.ndim() != 1 || a.shape(0) != 3)
        throw py::value_error(std::string(name) + " must be (x, y, theta), got an array of shape " + shape_str(a));
    return {a.data()[0], a.data()[1], a.data()[2]};
}

}  // namespace fpid_py

namespace {
// An (n, 2) array of finite wheel speeds [m/s] (left, right per row), named `name` in the error.
Array wheel_rows(const py::handle& obj, const char* name) {
    Array a = fpid_py::finite_array(obj, name);
    if (a.ndim() != 2 || a.shape(1) != 2)
        throw py::value_error(std::string(name) + " must have shape (n, 2) (left, right per step), got " +
                              fpid_py::shape_str(a));
    return a;
}

// fpid::RobotParams field by field, its enums by name.
void def_robot_params(py::module_& m) {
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
}

// One step, the actuation chain and the kinematics over whole sequences: what the Python plant and the
// open-loop bound call.
void def_robot_functions(py::module_& m) {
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

    // The open-loop bound chooses every command itself: the plant's chain and kinematics over whole sequences.
    m.def(
        "motor_sequence",
        [](const RobotParams& p, const py::handle& delayed) {
            fpid::validate(p);
            const Array u = wheel_rows(delayed, "delayed");
            const auto n = static_cast<std::size_t>(u.shape(0));
            Array motor({u.shape(0), py::ssize_t{2}});
            py::array_t<std::uint8_t> acted({u.shape(0), py::ssize_t{2}});
            static_assert(sizeof(fpid::MotorLimit) == sizeof(std::uint8_t));
            {
                py::gil_scoped_release release;
                fpid::motor_sequence(p, u.data(), n, motor.mutable_data(),
                                     reinterpret_cast<fpid::MotorLimit*>(acted.mutable_data()));
            }
            return py::make_tuple(motor, acted);
        },
        py::arg("params"), py::arg("delayed"));

    m.def(
        "drive_sequence",
        [](const RobotParams& p, const py::handle& start, const py::handle& motor, const py::handle& disturbance) {
            fpid::validate(p);
            const fpid::Pose p0 = fpid_py::pose_from(start, "start");
            const Array mo = wheel_rows(motor, "motor");
            Array dist;
            if (!disturbance.is_none()) {
                dist = wheel_rows(disturbance, "disturbance");
                if (dist.shape(0) != mo.shape(0))
                    throw py::value_error("disturbance must have one row per motor row (" + std::to_string(mo.shape(0)) +
                                          "), got " + std::to_string(dist.shape(0)));
            }
            const auto n = static_cast<std::size_t>(mo.shape(0));
            Array poses({mo.shape(0) + 1, py::ssize_t{3}});
            {
                py::gil_scoped_release release;
                fpid::drive_sequence(p, p0, mo.data(), disturbance.is_none() ? nullptr : dist.data(), n,
                                     poses.mutable_data());
            }
            return poses;
        },
        py::arg("params"), py::arg("start"), py::arg("motor"), py::arg("disturbance") = py::none());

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

}  // namespace

void register_robot(py::module_& m) {
    def_robot_params(m);
    def_robot_functions(m);
}
