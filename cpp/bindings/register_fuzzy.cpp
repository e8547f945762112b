#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>

#include "common.hpp"
#include "fpid/fuzzy/expression.hpp"
#include "fpid/fuzzy/engine.hpp"
#include "fpid/fuzzy/presets.hpp"
#include "fuzzy_common.hpp"

namespace py = pybind11;
using namespace fpid::fuzzy;
using fpid_py::Array;

namespace {

const std::pair<const char*, FisType> kFisType[] = {{"mamdani", FisType::mamdani}, {"sugeno", FisType::sugeno}};
const std::pair<const char*, TNorm> kTNorm[] = {
    {"min", TNorm::min},
    {"prod", TNorm::prod},
    {"bounded_difference", TNorm::bounded_difference},
    {"drastic_product", TNorm::drastic_product},
    {"einstein_product", TNorm::einstein_product},
    {"hamacher_product", TNorm::hamacher_product},
    {"nilpotent_minimum", TNorm::nilpotent_minimum}};
const std::pair<const char*, SNorm> kSNorm[] = {
    {"max", SNorm::max},
    {"probor", SNorm::probor},
    {"sum", SNorm::sum},
    {"bounded_sum", SNorm::bounded_sum},
    {"drastic_sum", SNorm::drastic_sum},
    {"einstein_sum", SNorm::einstein_sum},
    {"hamacher_sum", SNorm::hamacher_sum},
    {"nilpotent_maximum", SNorm::nilpotent_maximum},
    {"normalized_sum", SNorm::normalized_sum},
    {"unbounded_sum", SNorm::unbounded_sum}};
const std::pair<const char*, Connective> kConnective[] = {{"and", Connective::and_}, {"or", Connective::or_}};
const std::pair<const char*, AntecedentNode::Kind> kNodeKind[] = {{"is", AntecedentNode::Kind::proposition},
                                                                  {"and", AntecedentNode::Kind::and_},
                                                                  {"or", AntecedentNode::Kind::or_},
                                                                  {"not", AntecedentNode::Kind::not_}};

MFType mf_type(const std::string& name) {
    if (auto t = mf_type_from_string(name)) return *t;
    throw py::value_error("unknown membership function type '" + name + "'; expected " + mf_type_names());
}

// Enum-valued fields appear in Python as strings.
template <class C, class E, std::size_t N>
void string_field(py::class_<C>& cls, const char* name, E C::*field, const std::pair<const char*, E> (&table)[N]) {
    cls.def_property(
        name, [field, &table](const C& c) { return std::string(fpid_py::enum_name(c.*field, table)); },
        [field, &table, name](C& c, const std::string& v) { c.*field = fpid_py::parse_enum(v, table, name); });
}

Array parameter_vector(const ParameterMap& map, const py::handle& x) {
    Array a = fpid_py::finite_array(x, "x");
    if (a.ndim() != 1 || static_cast<std::size_t>(a.shape(0)) != map.size())
        throw py::value_error("x must have shape (" + std::to_string(map.size()) + ",), got " + fpid_py::shape_str(a));
    return a;
}

// The system's description as plain data (fpid/fuzzy/spec.hpp): its sets and variables.
void def_sets_and_variables(py::module_& m) {
    py::class_<MembershipFunction>(m, "MembershipFunction")
        .def(py::init([](std::string name, const std::string& type, std::vector<double> params, std::string expression) {
                 return MembershipFunction{std::move(name), mf_type(type), std::move(params), std::move(expression)};
             }),
             py::arg("name"), py::arg("type"), py::arg("params"), py::arg("expression") = std::string())
        .def_readwrite("name", &MembershipFunction::name)
        .def_property(
            "type", [](const MembershipFunction& f) { return std::string(to_string(f.type)); },
            [](MembershipFunction& f, const std::string& t) { f.type = mf_type(t); })
        .def_readwrite("params", &MembershipFunction::params)
        .def_readwrite("expression", &MembershipFunction::expression);

    m.def(
        "check_function",
        [](const std::string& text, std::size_t max_depth) {
            Expression::parse(text, {}, max_depth, true);
        },
        py::arg("text"), py::arg("max_depth"),
        "Checks the syntax of a Function formula (fpid/fuzzy/expression.hpp), any name taken as a variable; "
        "ValueError says what is wrong.");

    py::class_<Variable>(m, "Variable")
        .def(py::init([](std::string name, double lo, double hi, std::vector<MembershipFunction> mfs) {
                 return Variable{std::move(name), lo, hi, std::move(mfs)};
             }),
             py::arg("name"), py::arg("lo"), py::arg("hi"), py::arg("mfs"))
        .def_readwrite("name", &Variable::name)
        .def_readwrite("lo", &Variable::lo)
        .def_readwrite("hi", &Variable::hi)
        .def_readwrite("mfs", &Variable::mfs);
}

// Rules (flat and expression antecedents) and the whole spec.
void def_rules_and_spec(py::module_& m) {
    py::class_<AntecedentNode> node(m, "AntecedentNode");
    node.def(py::init([](const std::string& kind, bool output, int variable, int term, std::vector<double> hedges) {
                 return AntecedentNode{fpid_py::parse_enum(kind, kNodeKind, "kind"), output, variable, term,
                                       std::move(hedges)};
             }),
             py::arg("kind"), py::arg("output") = false, py::arg("variable") = 0, py::arg("term") = 1,
             py::arg("hedges") = std::vector<double>{})
        .def_readwrite("output", &AntecedentNode::output)
        .def_readwrite("variable", &AntecedentNode::variable)
        .def_readwrite("term", &AntecedentNode::term)
        .def_readwrite("hedges", &AntecedentNode::hedges);
    string_field(node, "kind", &AntecedentNode::kind, kNodeKind);

    py::class_<Rule> rule(m, "Rule");
    rule.def(py::init([](std::vector<int> ant, std::vector<int> cons, double w, const std::string& conn,
                         std::vector<double> ant_hedge, std::vector<double> cons_hedge,
                         std::vector<std::vector<double>> degree_hedge, std::vector<AntecedentNode> expression) {
                 return Rule{std::move(ant), std::move(cons), w, fpid_py::parse_enum(conn, kConnective, "connective"),
                             std::move(ant_hedge), std::move(cons_hedge), std::move(degree_hedge), std::move(expression)};
             }),
             py::arg("antecedent"), py::arg("consequent"), py::arg("weight") = 1.0, py::arg("connective") = "and",
             py::arg("antecedent_hedge") = std::vector<double>{}, py::arg("consequent_hedge") = std::vector<double>{},
             py::arg("degree_hedge") = std::vector<std::vector<double>>{},
             py::arg("expression") = std::vector<AntecedentNode>{})
        .def_readwrite("expression", &Rule::expression)
        .def_readwrite("antecedent", &Rule::antecedent)
        .def_readwrite("consequent", &Rule::consequent)
        .def_readwrite("weight", &Rule::weight)
        .def_readwrite("antecedent_hedge", &Rule::antecedent_hedge)
        .def_readwrite("consequent_hedge", &Rule::consequent_hedge)
        .def_readwrite("degree_hedge", &Rule::degree_hedge);
    string_field(rule, "connective", &Rule::connective, kConnective);

    py::class_<FisSpec> spec(m, "FisSpec");
    spec.def(py::init<>())
        .def_readwrite("name", &FisSpec::name)
        .def_readwrite("inputs", &FisSpec::inputs)
        .def_readwrite("outputs", &FisSpec::outputs)
        .def_readwrite("rules", &FisSpec::rules)
        .def_readwrite("output_samples", &FisSpec::output_samples)
        .def_readwrite("output_lock_previous", &FisSpec::output_lock_previous)
        .def_property(
            "output_defuzz",
            [](const FisSpec& s) {
                std::vector<std::string> names;
                for (Defuzz d : s.output_defuzz) names.emplace_back(to_string(d));
                return names;
            },
            [](FisSpec& s, const std::vector<std::string>& names) {
                std::vector<Defuzz> methods;
                for (const auto& n : names) methods.push_back(fpid_py::parse_enum(n, kDefuzzNames, "output_defuzz"));
                s.output_defuzz = std::move(methods);
            })
        .def("validate", [](const FisSpec& s) { validate(s); });
    string_field(spec, "type", &FisSpec::type, kFisType);
    string_field(spec, "and_method", &FisSpec::and_method, kTNorm);
    string_field(spec, "or_method", &FisSpec::or_method, kSNorm);
    string_field(spec, "imp_method", &FisSpec::imp_method, kTNorm);
    string_field(spec, "agg_method", &FisSpec::agg_method, kSNorm);
    string_field(spec, "defuzz", &FisSpec::defuzz, kDefuzzNames);
}

// Which numbers of a spec a vector of coordinates sets (fpid/fuzzy/parameters.hpp).
void def_parameter_map(py::module_& m) {
    py::class_<ParameterMap>(m, "ParameterMap")
        .def(py::init([](const std::vector<py::tuple>& links, std::size_t size, const FisSpec& spec, bool order_centres) {
                 static const std::pair<const char*, ParameterKind> kinds[] = {
                     {"input_mf", ParameterKind::input_mf}, {"output_mf", ParameterKind::output_mf},
                     {"consequent", ParameterKind::consequent}, {"weight", ParameterKind::weight}};
                 std::vector<ParameterLink> out;
                 for (std::size_t l = 0; l < links.size(); ++l) {
                     const py::tuple& t = links[l];
                     if (t.size() != 7)
                         throw py::value_error("links[" + std::to_string(l) +
                                               "] must be (kind, a, b, k, source, scale, offset)");
                     ParameterLink link;
                     link.slot.kind = fpid_py::parse_enum(t[0].cast<std::string>(), kinds, "kind");
                     const bool set = link.slot.kind == ParameterKind::input_mf || link.slot.kind == ParameterKind::output_mf;
                     (set ? link.slot.variable : link.slot.rule) = t[1].cast<std::size_t>();
                     (set ? link.slot.set : link.slot.output) = t[2].cast<std::size_t>();
                     link.slot.k = t[3].cast<std::size_t>();
                     link.source = t[4].cast<long>();
                     link.scale = t[5].cast<double>();
                     link.offset = t[6].cast<double>();
                     out.push_back(link);
                 }
                 return ParameterMap(std::move(out), size, spec, order_centres);
             }),
             py::arg("links"), py::arg("size"), py::arg("spec"), py::arg("order_centres") = true)
        .def_property_readonly("size", &ParameterMap::size)
        .def(
            "apply",
            [](const ParameterMap& map, const py::handle& x, FisSpec spec) {
                Array a = parameter_vector(map, x);
                map.apply(a.data(), spec);
                return spec;
            },
            py::arg("x"), py::arg("spec"));
}

// The FLC interface, every kind's methods (type-1, type-2, trees).
void def_flc(py::module_& m) {
    // What a controller runs, of any kind (fpid/fuzzy/flc.hpp): the methods every kind has are bound here once.
    py::class_<Flc, std::shared_ptr<Flc>>(m, "Flc")
        .def_property_readonly("n_inputs", &Flc::n_inputs)
        .def_property_readonly("n_outputs", &Flc::n_outputs)
        .def(
            "evaluate",
            [](const Flc& f, const py::handle& x) {
                Array a = fpid_py::flc_point(f, x);
                Array y(static_cast<py::ssize_t>(f.n_outputs()));
                f.evaluate(a.data(), y.mutable_data());
                return y;
            },
            py::arg("x"))
        .def(
            "evaluate_batch",
            [](const Flc& f, const py::handle& X, int threads) {
                Array a = fpid_py::finite_array(X, "X");
                if (a.ndim() != 2 || static_cast<std::size_t>(a.shape(1)) != f.n_inputs())
                    throw py::value_error("X must have shape (n, " + std::to_string(f.n_inputs()) + "), got " +
                                          fpid_py::shape_str(a));
                // Checked and C-contiguous: the engine reads numpy's own buffer and writes the result's.
                const std::size_t n = static_cast<std::size_t>(a.shape(0));
                Array y({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(f.n_outputs())});
                const double* in = a.data();
                double* out = y.mutable_data();
                {
                    py::gil_scoped_release release;
                    f.evaluate_batch(in, n, out, threads);
                }
                return y;
            },
            py::arg("X"), py::arg("threads") = 0);
}

// The type-1 engine: compiled once from a spec, evaluated in batches without the GIL.
void def_engine(py::module_& m) {
    py::class_<Engine, Flc, std::shared_ptr<Engine>> engine(m, "FuzzyEngine");
    fpid_py::def_engine_init<Engine, FisSpec>(engine);
    engine.def_property_readonly("spec", &Engine::spec)
        .def_property_readonly("samples", [](const Engine& e) { return e.options().samples; })
        .def_property_readonly("sampling",
                               [](const Engine& e) { return std::string(fpid_py::enum_name(e.options().sampling, fpid_py::kSampling)); })
        .def_property_readonly("clamp_inputs", [](const Engine& e) { return e.options().clamp_inputs; })
        .def_property_readonly("no_fire_value", [](const Engine& e) { return e.options().no_fire_value; })
        .def_property_readonly("stateful", &Engine::stateful)
        .def(
            "evaluate_sequence",
            [](const Engine& e, const py::handle& X, const py::handle& state) {
                Array a = fpid_py::finite_array(X, "X");
                if (a.ndim() != 2 || static_cast<std::size_t>(a.shape(1)) != e.n_inputs())
                    throw py::value_error("X must have shape (n, " + std::to_string(e.n_inputs()) + "), got " +
                                          fpid_py::shape_str(a));
                const auto no = static_cast<py::ssize_t>(e.n_outputs());
                // A copy: the caller's state is not changed; the new one is returned.
                Array st = Array::ensure(state);
                if (!st || st.ndim() != 2 || st.shape(0) != 2 || st.shape(1) != no)
                    throw py::value_error("state must have shape (2, " + std::to_string(no) + "), got " +
                                          (st ? fpid_py::shape_str(st) : std::string("no array")));
                Array s2({py::ssize_t{2}, no});
                std::copy(st.data(), st.data() + 2 * no, s2.mutable_data());
                for (py::ssize_t o = 0; o < no; ++o)
                    if (std::isinf(s2.data()[no + o]))
                        throw py::value_error("state[1][" + std::to_string(o) + "] (a last finite value) must be "
                                              "finite or NaN, got " + std::to_string(s2.data()[no + o]));
                const std::size_t n = static_cast<std::size_t>(a.shape(0));
                Array y({static_cast<py::ssize_t>(n), no});
                const double* in = a.data();
                double* out = y.mutable_data();
                double* sp = s2.mutable_data();
                {
                    py::gil_scoped_release release;
                    e.evaluate_sequence(in, n, out, sp);
                }
                return py::make_tuple(y, s2);
            },
            py::arg("X"), py::arg("state"))
        .def(
            "set_parameters",
            [](Engine& e, const ParameterMap& map, const py::handle& x) {
                Array a = parameter_vector(map, x);
                e.set_parameters(map, a.data());
            },
            py::arg("map"), py::arg("x"))
        .def(
            "trace",
            [](const Engine& e, const py::handle& x) {
                Array a = fpid_py::flc_point(e, x);
                Trace t = e.trace(a.data());
                py::dict d;
                d["input_memberships"] = t.input_memberships;
                d["firing_strengths"] = t.firing_strengths;
                d["aggregated"] = t.aggregated;
                d["sample_points"] = t.sample_points;
                d["outputs"] = t.outputs;
                return d;
            },
            py::arg("x"));
}

// The paper's FLC, the kernel chosen at run time, and single operator and set evaluations.
void def_fuzzy_functions(py::module_& m) {
    m.def("paper_flc_spec", &paper_flc, py::arg("sigma") = 0.1416);
    m.def("simd_kernel", &simd_kernel);
    // The operator families the engine uses, one pair of values at a time (for tests and users checking them).
    m.def("tnorm", [](const std::string& name, double a, double b) {
        return tnorm(fpid_py::parse_enum(name, kTNorm, "tnorm"), a, b);
    }, py::arg("name"), py::arg("a"), py::arg("b"));
    m.def("snorm", [](const std::string& name, double a, double b) {
        return snorm(fpid_py::parse_enum(name, kSNorm, "snorm"), a, b);
    }, py::arg("name"), py::arg("a"), py::arg("b"));
    m.def("mf_param_count", [](const std::string& type, std::size_t n_inputs) {
        return mf_param_count(mf_type(type), n_inputs);
    }, py::arg("type"), py::arg("n_inputs") = 1);
    m.def(
        "membership",
        [](const MembershipFunction& mf, const py::handle& x) {
            if (is_output_term(mf.type))
                throw py::value_error("membership: " + std::string(to_string(mf.type)) + " is a Sugeno output term");
            validate_mf(mf, "membership '" + mf.name + "' (" + to_string(mf.type) + ")", 1);
            Array a = fpid_py::finite_array(x, "x");
            Array y(a.request().shape);
            for (py::ssize_t i = 0; i < a.size(); ++i) y.mutable_data()[i] = membership(mf, a.data()[i]);
            return y;
        },
        py::arg("mf"), py::arg("x"));
}

}  // namespace

void register_fuzzy(py::module_& m) {
    def_sets_and_variables(m);
    def_rules_and_spec(m);
    def_parameter_map(m);
    def_flc(m);
    def_engine(m);
    def_fuzzy_functions(m);
}
