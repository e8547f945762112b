// FIS trees (fpid/fuzzy/tree.hpp); evaluate, evaluate_batch (the GIL released), n_inputs and n_outputs come from
// the base Flc (register_fuzzy).
#include <pybind11/stl.h>

#include <memory>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "fpid/fuzzy/tree.hpp"

namespace py = pybind11;
using namespace fpid::fuzzy;

namespace {

using Port = std::pair<std::size_t, std::size_t>;  // (member, variable)

std::vector<Port> ports(const std::vector<TreePort>& v) {
    std::vector<Port> out;
    for (const auto& p : v) out.emplace_back(p.member, p.variable);
    return out;
}

}  // namespace

void register_tree(py::module_& m) {
    py::class_<Tree, Flc, std::shared_ptr<Tree>>(m, "FisTree")
        .def(py::init([](const std::vector<std::pair<std::string, std::shared_ptr<Flc>>>& members,
                         const std::vector<std::tuple<std::size_t, std::size_t, std::size_t, std::size_t>>& connections,
                         const std::vector<Port>& outputs) {
                 std::vector<TreeMember> ms;
                 for (const auto& [name, system] : members) ms.push_back({name, system});
                 std::vector<TreeConnection> cs;
                 for (const auto& [fm, fv, tm, tv] : connections) cs.push_back({{fm, fv}, {tm, tv}});
                 std::vector<TreePort> os;
                 for (const auto& [om, ov] : outputs) os.push_back({om, ov});
                 return std::make_shared<Tree>(std::move(ms), std::move(cs), std::move(os));
             }),
             py::arg("members"), py::arg("connections"), py::arg("outputs") = std::vector<Port>{})
        .def_property_readonly("input_ports", [](const Tree& t) { return ports(t.input_ports()); })
        .def_property_readonly("output_ports", [](const Tree& t) { return ports(t.output_ports()); })
        .def_property_readonly("order", &Tree::order);
}
