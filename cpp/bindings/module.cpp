#include <pybind11/pybind11.h>

namespace py = pybind11;

void register_fuzzy(py::module_& m);
void register_optimize(py::module_& m);
void register_robot(py::module_& m);
void register_control(py::module_& m);
void register_rollout(py::module_& m);
void register_math(py::module_& m);
void register_type2(py::module_& m);
void register_tree(py::module_& m);

PYBIND11_MODULE(_core, m) {
    m.doc() = "fpid C++ core (private): use the fpid_core package instead.";
    m.attr("__version__") = FPID_VERSION;
    register_fuzzy(m);
    register_optimize(m);
    register_robot(m);
    register_control(m);
    register_rollout(m);
    register_math(m);
    register_type2(m);
    register_tree(m);
}
