// Interval type-2 systems (fpid/fuzzy/type2.hpp); register_control's FuzzyPID takes their engines as any Flc.
#include <pybind11/stl.h>

#include <memory>

#include "common.hpp"
#include "fpid/fuzzy/type2.hpp"
#include "fuzzy_common.hpp"

namespace py = pybind11;
using fpid_py::Array;
using namespace fpid::fuzzy;

namespace {

const std::pair<const char*, TypeReduction> kTypeReduction[] = {{"karnikmendel", TypeReduction::karnik_mendel},
                                                                 {"ekm", TypeReduction::ekm},
                                                                 {"iasc", TypeReduction::iasc},
                                                                 {"eiasc", TypeReduction::eiasc}};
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

    // evaluate, evaluate_batch, n_inputs and n_outputs come from the base Flc (register_fuzzy).
    py::class_<Type2Engine, Flc, std::shared_ptr<Type2Engine>> engine(m, "Type2Engine");
    fpid_py::def_engine_init<Type2Engine, Type2Spec>(engine);
    engine.def_property_readonly("spec", &Type2Engine::spec)
        .def(
            "trace",
            [](const Type2Engine& e, const py::handle& x) {
                Array a = fpid_py::flc_point(e, x);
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
}
