// fpid_core._core.libm_*: the C library's elementwise math on float64 arrays (see fpid/util/libm.hpp for why).
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>

#include "fpid/util/libm.hpp"

namespace py = pybind11;

void register_math(py::module_& m) {
    namespace lm = fpid::libm;
    // Arrays in, arrays out; Eigen::Ref binds a contiguous float64 numpy array without a copy.
    m.def("libm_sin", &lm::sin, py::arg("x"));
    m.def("libm_cos", &lm::cos, py::arg("x"));
    m.def("libm_exp10", &lm::exp10, py::arg("x"));
    m.def("libm_log10", &lm::log10, py::arg("x"));
    m.def("libm_atan2", &lm::atan2, py::arg("y"), py::arg("x"));
    m.def("libm_hypot", &lm::hypot, py::arg("x"), py::arg("y"));
}
