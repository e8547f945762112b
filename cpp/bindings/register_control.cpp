#include <pybind11/stl.h>

#include <array>
#include <limits>
#include <memory>

#include "common.hpp"
#include "fpid/control/controllers.hpp"
#include "robot_common.hpp"

namespace py = pybind11;
using fpid_py::Array;
using namespace fpid;

namespace {

Array gains_array(const py::handle& obj, std::size_t expected, const char* who) {
    Array a = fpid_py::finite_array(obj, "gains");
    if (a.ndim() != 1 || static_cast<std::size_t>(a.shape(0)) != expected)
        throw py::value_error(std::string(who) + ": gains must have shape (" + std::to_string(expected) +
                              ",), got " + fpid_py::shape_str(a));
    return a;
}

// What a block runs of an FLC from Python. A type-1 engine can change in place there (set_parameters) while
// the controller runs: the controller gets an independent engine with the same system and options. A type-2
// engine cannot change, and is shared.
std::shared_ptr<const fuzzy::Flc> own(const std::shared_ptr<fuzzy::Flc>& flc) {
    if (const fuzzy::Engine* e = flc->as_type1()) return std::make_shared<const fuzzy::Engine>(e->spec(), e->options());
    return flc;
}

Array gains_of(const Controller& c) {
    Array out(static_cast<py::ssize_t>(c.n_gains()));
    c.get_gains(out.mutable_data());
    return out;
}

// The interface every controller shares: gains, reset, one step.
void def_controller_base(py::module_& m) {
    py::class_<Controller>(m, "Controller")
        .def_property_readonly("name", [](const Controller& c) { return std::string(c.name()); })
        .def_property_readonly("n_gains", &Controller::n_gains)
        .def_property("gains", &gains_of,
                      [](Controller& c, const py::handle& g) {
                          Array a = gains_array(g, c.n_gains(), c.name());
                          c.set_gains(a.data(), c.n_gains());
                      })
        .def(
            "setup",
            [](Controller& c, double dt, double half_track, const std::string& sign, double speed_limit,
               double accel_limit, int delay_steps, const std::string& integration) {
                c.setup({dt, half_track, fpid_py::parse_enum(sign, fpid_py::kWheelSign, "wheel_sign"), speed_limit,
                         accel_limit, delay_steps,
                         fpid_py::parse_enum(integration, fpid_py::kIntegration, "integration")});
            },
            py::arg("dt"), py::arg("half_track"), py::arg("wheel_sign"),
            py::arg("wheel_speed_limit") = std::numeric_limits<double>::infinity(),
            py::arg("wheel_accel_limit") = std::numeric_limits<double>::infinity(), py::arg("delay_steps") = 0,
            py::arg("integration") = "heading_first")
        .def_property_readonly("dt", [](const Controller& c) { return c.context().dt; })
        .def_property_readonly("half_track", [](const Controller& c) { return c.context().half_track; })
        .def_property_readonly("wheel_sign",
                               [](const Controller& c) { return std::string(to_string(c.context().wheel_sign)); })
        .def("reset", &Controller::reset)
        .def(
            "step",
            [](Controller& c, const py::handle& pose, const py::handle& reference, double v_r, double omega_r,
               double t) {
                ControlInput in;
                in.pose = fpid_py::pose_from(pose, "pose");
                in.reference = fpid_py::pose_from(reference, "reference_pose");
                if (!std::isfinite(v_r) || !std::isfinite(omega_r) || !std::isfinite(t))
                    throw py::value_error("v_r, omega_r and t must be finite");
                in.v_r = v_r;
                in.omega_r = omega_r;
                in.t = t;
                const WheelSpeeds w = c.step(in);
                return py::make_tuple(w.left, w.right);
            },
            py::arg("pose"), py::arg("reference_pose"), py::arg("v_r") = 0.0, py::arg("omega_r") = 0.0,
            py::arg("t") = 0.0)
        .def("clone", [](const Controller& c) { return c.clone(); });
}

// The controllers the core runs, and a generated C controller loaded by address.
void def_controllers(py::module_& m) {
    py::class_<FuzzyPID, Controller>(m, "FuzzyPID")
        // engines: FuzzyEngine or Type2Engine objects (any Flc), one for all blocks or one per block.
        .def(py::init([](const std::vector<std::shared_ptr<fuzzy::Flc>>& engines, const py::handle& gains,
                         const std::string& frame, bool feedforward, const py::kwargs& loop) {
                 const LoopOptions opt = fpid_py::loop_options(loop);
                 if (engines.size() != 1 && engines.size() != FuzzyPID::kBlocks)
                     throw py::value_error("fis must be one engine or 6 (one per block), got " +
                                           std::to_string(engines.size()));
                 std::array<std::shared_ptr<const fuzzy::Flc>, FuzzyPID::kBlocks> flc;
                 for (std::size_t b = 0; b < FuzzyPID::kBlocks; ++b) {
                     const std::shared_ptr<fuzzy::Flc>& e = engines[engines.size() == 1 ? 0 : b];
                     if (!e) throw py::type_error("fis engines must not be None");
                     flc[b] = (engines.size() == 1 && b > 0) ? flc[0] : own(e);
                 }
                 Array g = gains_array(gains, FuzzyPID::kGains, "FuzzyPID");
                 return std::make_unique<FuzzyPID>(flc, g.data(),
                                                   fpid_py::parse_enum(frame, fpid_py::kErrorFrame, "error_frame"),
                                                   feedforward, opt);
             }),
             py::arg("engines"), py::arg("gains"), py::arg("error_frame") = "robot", py::arg("feedforward") = false)
        .def_property_readonly("error_frame", [](const FuzzyPID& c) { return std::string(to_string(c.error_frame())); })
        .def_property_readonly("feedforward", &FuzzyPID::feedforward)
        .def_property_readonly("loop", [](const FuzzyPID& c) { return fpid_py::loop_dict(c.options()); })
        .def_property_readonly("last_uf", [](const FuzzyPID& c) {
            Array out(static_cast<py::ssize_t>(FuzzyPID::kBlocks));
            for (std::size_t b = 0; b < FuzzyPID::kBlocks; ++b) out.mutable_data()[b] = c.block(b).last_uf();
            return out;
        });

    py::class_<LinearPID, Controller>(m, "LinearPID")
        .def(py::init([](const py::handle& gains, const std::string& frame, bool feedforward, const py::kwargs& loop) {
                 const LoopOptions opt = fpid_py::loop_options(loop);
                 Array g = gains_array(gains, LinearPID::kGains, "LinearPID");
                 return std::make_unique<LinearPID>(
                     g.data(), fpid_py::parse_enum(frame, fpid_py::kErrorFrame, "error_frame"), feedforward, opt);
             }),
             py::arg("gains"), py::arg("error_frame") = "robot", py::arg("feedforward") = false)
        .def_property_readonly("error_frame", [](const LinearPID& c) { return std::string(to_string(c.error_frame())); })
        .def_property_readonly("feedforward", &LinearPID::feedforward)
        .def_property_readonly("loop", [](const LinearPID& c) { return fpid_py::loop_dict(c.options()); });

    py::class_<Kanayama, Controller>(m, "Kanayama")
        .def(py::init<double, double, double>(), py::arg("kx") = 10.0, py::arg("ky") = 64.0, py::arg("ktheta") = 16.0);
    // Addresses come from ctypes (fpid_core.codegen.compile_and_load); the library must outlive the controller.
    py::class_<CController, Controller>(m, "CController")
        .def(py::init([](std::uintptr_t init, std::uintptr_t step, std::size_t state_size, bool single) {
                 CControllerFunctions f;
                 f.init = init;
                 f.step = step;
                 f.state_size = state_size;
                 f.single_precision = single;
                 return std::make_unique<CController>(f);
             }),
             py::arg("init"), py::arg("step"), py::arg("state_size"), py::arg("single_precision") = false);
}

}  // namespace

void register_control(py::module_& m) {
    def_controller_base(m);
    def_controllers(m);
}
