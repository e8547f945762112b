// What the bindings of the FLC kinds share (register_fuzzy: their base Flc and FuzzyEngine; register_type2:
// Type2Engine): the engine options every kind is built with, and the check of one input point.
#pragma once

#include <pybind11/stl.h>

#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "common.hpp"
#include "fpid/fuzzy/engine.hpp"
#include "fpid/fuzzy/flc.hpp"

namespace fpid_py {

inline const std::pair<const char*, fpid::fuzzy::Sampling> kSampling[] = {{"linspace", fpid::fuzzy::Sampling::linspace},
                                                                           {"midpoint", fpid::fuzzy::Sampling::midpoint},
                                                                           {"stepped", fpid::fuzzy::Sampling::stepped}};

// x as one input point of `flc`: finite, of shape (n_inputs,).
inline Array flc_point(const fpid::fuzzy::Flc& flc, const py::handle& x) {
    Array a = finite_array(x, "x");
    if (a.ndim() != 1 || static_cast<std::size_t>(a.shape(0)) != flc.n_inputs())
        throw py::value_error("x must have shape (" + std::to_string(flc.n_inputs()) + ",), got " + shape_str(a));
    return a;
}

// The constructor of an FLC kind E from its spec and the options of every kind, as Python keywords:
// E(spec, samples=101, sampling="linspace", clamp_inputs=False, no_fire_value=None).
template <class E, class Spec>
void def_engine_init(py::class_<E, fpid::fuzzy::Flc, std::shared_ptr<E>>& cls) {
    cls.def(py::init([](Spec s, int samples, const std::string& sampling, bool clamp, std::optional<double> no_fire) {
                fpid::fuzzy::EngineOptions o;
                o.samples = samples;
                o.sampling = parse_enum(sampling, kSampling, "sampling");
                o.clamp_inputs = clamp;
                o.no_fire_value = no_fire;
                return std::make_shared<E>(std::move(s), o);
            }),
            py::arg("spec"), py::arg("samples") = 101, py::arg("sampling") = "linspace",
            py::arg("clamp_inputs") = false, py::arg("no_fire_value") = py::none());
}

}  // namespace fpid_py
