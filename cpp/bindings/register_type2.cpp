// Interval type-2 systems (fpid/fuzzy/type2.hpp) and the fuzzy PID controller built on them.
#include <pybind11/stl.h>

#include <array>
#include <memory>

#include "common.hpp"
#include "fpid/control/controllers.hpp"
#include "fpid/fuzzy/type2.hpp"
#include "robot_common.hpp"

namespace py = pybind11;
using fpid_py::Array;
using namespace fpid::fuzzy;

namespace {

const std::pair<const char*, TypeReduction> kTypeReduction[] = {{"karnikmendel", TypeReduction::karnik_mendel},
                                                                 {"ekm", TypeReduction::ekm},
                                                                 {"iasc", TypeReduction::iasc},
                                                                 {"eiasc", TypeReduction::eiasc}};
const std::pair<const char*, Sampling> kSampling[] = {{"linspace", Sampling::linspace},
                                                       {"midpoint", Sampling::midpoint},
                                                       {"stepped", Sampling::stepped}};

Array row(const Type2Engine& e, const py::handle& x) {
    Array a = fpid_py::finite_array(x, "x");
    if (a.ndim() != 1 || static_cast<std::size_t>(a.shape(0)) != e.n_inputs())
        throw py::value_error("x must have shape (" + std::to_string(e.n_inputs()) + ",), got " + fpid_py::shape_str(a));
    return a;
}

}  // namespace

void register_type2(py::module_& m) {
    py::class_<LowerMF>(m, "LowerMF")
        .def(py::init([](double scale, std::vector<double> lag) { return LowerMF{scale, std::move(lag)}; }),
             py::arg("scale") = 1.0, py::arg("lag") = std::vector<double>{0.0})
        .def_readwrite("scale", &LowerMF::scale)
        .def_readwrite("lag", &LowerMF::lag);

    py::class_<Type2Spec> spec(m, "Type2Spec");
    spec.def(py::init([](FisSpec upper, std::vector<std::vector<LowerMF>> in, std::vector<std::vector<LowerMF>> out,
                         const std::string& method) {
                 return Type2Spec{std::move(upper), std::move(in), std::move(out),
                                  fpid_py::parse_enum(method, kTypeReduction, "type_reduction")};
             }),
             py::arg("upper"), py::arg("input_lower"), py::arg("output_lower"), py::arg("type_reduction") = "karnikmendel")
        .def_readwrite("upper", &Type2Spec::upper)
        .def_readwrite("input_lower", &Type2Spec::input_lower)
        .def_readwrite("output_lower", &Type2Spec::output_lower)
        .def_property(
            "type_reduction", [](const Type2Spec& s) { return std::string(to_string(s.type_reduction)); },
            [](Type2Spec& s, const std::string& v) { s.type_reduction = fpid_py::parse_enum(v, kTypeReduction, "type_reduction"); })
        .def("validate", [](const Type2Spec& s) { validate(s); });

    py::class_<Type2Engine, std::shared_ptr<Type2Engine>>(m, "Type2Engine")
        .def(py::init([](Type2Spec s, int samples, const std::string& sampling, bool clamp, std::optional<double> no_fire) {
                 EngineOptions o;
                 o.samples = samples;
                 o.sampling = fpid_py::parse_enum(sampling, kSampling, "sampling");
                 o.clamp_inputs = clamp;
                 o.no_fire_value = no_fire;
                 return std::make_shared<Type2Engine>(std::move(s), o);
             }),
             py::arg("spec"), py::arg("samples") = 101, py::arg("sampling") = "linspace",
             py::arg("clamp_inputs") = false, py::arg("no_fire_value") = py::none())
        .def_property_readonly("n_inputs", &Type2Engine::n_inputs)
        .def_property_readonly("n_outputs", &Type2Engine::n_outputs)
        .def_property_readonly("spec", &Type2Engine::spec)
        .def(
            "evaluate",
            [](const Type2Engine& e, const py::handle& x) {
                Array a = row(e, x);
                Array y(static_cast<py::ssize_t>(e.n_outputs()));
                e.evaluate(a.data(), y.mutable_data());
                return y;
            },
            py::arg("x"))
        .def(
            "evaluate_batch",
            [](const Type2Engine& e, const py::handle& X, int threads) {
                Array a = fpid_py::finite_array(X, "X");
                if (a.ndim() != 2 || static_cast<std::size_t>(a.shape(1)) != e.n_inputs())
                    throw py::value_error("X must have shape (n, " + std::to_string(e.n_inputs()) + "), got " +
                                          fpid_py::shape_str(a));
                const std::size_t n = static_cast<std::size_t>(a.shape(0));
                Array y({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(e.n_outputs())});
                const double* in = a.data();
                double* out = y.mutable_data();
                {
                    py::gil_scoped_release release;
                    e.evaluate_batch(in, n, out, threads);
                }
                return y;
            },
            py::arg("X"), py::arg("threads") = 0)
        .def(
            "trace",
            [](const Type2Engine& e, const py::handle& x) {
                Array a = row(e, x);
                Type2Trace t = e.trace(a.data());
                py::dict d;
                d["firing_lower"] = t.firing_lower;
                d["firing_upper"] = t.firing_upper;
                d["y_lower"] = t.y_lower;
                d["y_upper"] = t.y_upper;
                d["outputs"] = t.outputs;
                return d;
            },
            py::arg("x"));

    m.def("lower_membership", [](const MembershipFunction& mf, const LowerMF& lower, const py::handle& x) {
        if (is_output_term(mf.type))
            throw py::value_error("lower_membership: " + std::string(to_string(mf.type)) + " is a Sugeno output term");
        const std::string at = "membership '" + mf.name + "' (" + to_string(mf.type) + ")";
        validate_mf(mf, at, 1);
        // Validated through a one-set system, so the messages are the engine's.
        Type2Spec probe;
        probe.upper.inputs = {{"x", 0.0, 1.0, {mf}}};
        probe.upper.outputs = {{"y", 0.0, 1.0, {mf}}};
        probe.upper.rules = {{{1}, {1}}};
        probe.input_lower = {{lower}};
        validate(probe);
        Array a = fpid_py::finite_array(x, "x");
        Array y(a.request().shape);
        for (py::ssize_t i = 0; i < a.size(); ++i) y.mutable_data()[i] = lower_membership(mf, lower, a.data()[i]);
        return y;
    }, py::arg("mf"), py::arg("lower"), py::arg("x"));

    // FuzzyPID (bound in register_control) with six type-2 FLCs: an overload tried after the type-1 one.
    auto pid = py::reinterpret_borrow<py::class_<fpid::FuzzyPID, fpid::Controller>>(m.attr("FuzzyPID"));
    pid.def(py::init([](const std::vector<std::shared_ptr<Type2Engine>>& engines, const py::handle& gains,
                        const std::string& frame, bool feedforward, const py::kwargs& loop) {
                const fpid::LoopOptions opt = fpid_py::loop_options(loop);
                if (engines.size() != fpid::FuzzyPID::kBlocks)
                    throw py::value_error("fis must be 6 type-2 engines (one per block), got " + std::to_string(engines.size()));
                std::array<std::shared_ptr<const Type2Engine>, fpid::FuzzyPID::kBlocks> flc;
                for (std::size_t b = 0; b < flc.size(); ++b) {
                    if (!engines[b]) throw py::type_error("fis engines must not be None");
                    flc[b] = engines[b];
                }
                Array g = fpid_py::finite_array(gains, "gains");
                if (g.ndim() != 1 || static_cast<std::size_t>(g.shape(0)) != fpid::FuzzyPID::kGains)
                    throw py::value_error("FuzzyPID: gains must have shape (24,), got " + fpid_py::shape_str(g));
                return std::make_unique<fpid::FuzzyPID>(flc, g.data(),
                                                        fpid_py::parse_enum(frame, fpid_py::kErrorFrame, "error_frame"),
                                                        feedforward, opt);
            }),
            py::arg("engines"), py::arg("gains"), py::arg("error_frame") = "robot", py::arg("feedforward") = false);
}
