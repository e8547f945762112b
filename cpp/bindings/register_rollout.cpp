#include <pybind11/stl.h>

#include <limits>
#include <memory>

#include "common.hpp"
#include "fpid/rollout.hpp"
#include "robot_common.hpp"

namespace py = pybind11;
using fpid_py::Array;
using namespace fpid;

namespace {

const std::pair<const char*, Window> kWindow[] = {{"paper", Window::paper}, {"strict", Window::strict}};

// (N+1, 6) [t x y theta v omega]; finiteness and time are checked by fpid::validate with column names.
Reference reference_from(const py::handle& obj) {
    Array a = Array::ensure(obj);
    if (!a) throw py::type_error("reference must be an array of numbers of shape (N+1, 6)");
    if (a.ndim() != 2 || a.shape(1) != 6)
        throw py::value_error("reference must have shape (N+1, 6) with columns [t, x, y, theta, v, omega], got " +
                              fpid_py::shape_str(a));
    return Reference::from_rows(a.data(), static_cast<std::size_t>(a.shape(0)));
}

Disturbance disturbance_from(const py::handle& obj, std::size_t n) {
    Disturbance d;
    if (obj.is_none()) return d;
    Array a = fpid_py::finite_array(obj, "disturbance");
    if (a.ndim() != 2 || a.shape(1) != 2 || static_cast<std::size_t>(a.shape(0)) != n)
        throw py::value_error("disturbance must have shape (" + std::to_string(n) + ", 2) [left, right] in m/s, got " +
                              fpid_py::shape_str(a));
    d.left.resize(n);
    d.right.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
        d.left[k] = a.data()[2 * k];
        d.right[k] = a.data()[2 * k + 1];
    }
    return d;
}

Array rows(const std::vector<double>& v, std::size_t n, std::size_t cols) {
    Array out({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(cols)});
    std::copy(v.begin(), v.end(), out.mutable_data());
    return out;
}

py::dict metrics_dict(const WindowMetrics& m) {
    py::dict d;
    d["samples"] = m.samples;
    d["mse_x"] = m.mse_x;
    d["mse_y"] = m.mse_y;
    d["mse_theta"] = m.mse_theta;
    d["mse_path"] = m.mse_path;
    d["rmse_x"] = m.rmse_x;
    d["rmse_y"] = m.rmse_y;
    d["rmse_theta"] = m.rmse_theta;
    d["max_abs_x"] = m.max_abs_x;
    d["max_abs_y"] = m.max_abs_y;
    d["max_abs_theta"] = m.max_abs_theta;
    d["iae_x"] = m.iae_x;
    d["iae_y"] = m.iae_y;
    d["iae_theta"] = m.iae_theta;
    d["ise_x"] = m.ise_x;
    d["ise_y"] = m.ise_y;
    d["ise_theta"] = m.ise_theta;
    d["itae_x"] = m.itae_x;
    d["itae_y"] = m.itae_y;
    d["itae_theta"] = m.itae_theta;
    d["effort"] = m.effort;
    d["total_variation"] = m.total_variation;
    d["saturated_fraction"] = m.saturated_fraction;
    return d;
}

py::dict result_dict(const SimResult& r) {
    const std::size_t n = r.n_samples;
    py::dict d;
    Array t(static_cast<py::ssize_t>(n));
    std::copy(r.t.begin(), r.t.end(), t.mutable_data());
    d["t"] = t;
    d["pose"] = rows(r.pose, n, 3);
    d["measured_pose"] = rows(r.measured_pose, n, 3);
    d["reference_pose"] = rows(r.reference_pose, n, 3);
    d["error"] = rows(r.error, n, 3);
    d["commanded"] = rows(r.commanded, n, 2);
    d["applied"] = rows(r.applied, n, 2);
    py::array_t<bool> sat(static_cast<py::ssize_t>(n));
    for (std::size_t k = 0; k < n; ++k) sat.mutable_data()[k] = r.saturated[k] != 0;
    d["saturated"] = sat;
    d["diverged"] = r.diverged;
    d["diverged_at"] = r.diverged ? py::object(py::int_(r.diverged_at)) : py::object(py::none());
    py::dict m;
    m["paper"] = metrics_dict(r.metrics.paper);
    m["strict"] = metrics_dict(r.metrics.strict);
    d["metrics"] = m;
    return d;
}

void check_threads(int threads) {
    if (threads < 0) throw py::value_error("threads must be >= 0 (0 = all cores), got " + std::to_string(threads));
}

}  // namespace

void register_rollout(py::module_& m) {
    m.def(
        "simulate",
        [](const py::handle& reference, const Controller& controller, const RobotParams& robot,
           const py::handle& initial_pose, const py::handle& disturbance, double runaway_bound) {
            const Reference ref = reference_from(reference);
            const Pose p0 = fpid_py::pose_from(initial_pose, "initial_pose");
            const Disturbance dist = disturbance_from(disturbance, ref.size());
            SimOptions opt;
            opt.runaway_bound = runaway_bound;
            // A private copy: the caller's controller keeps its state, and no other thread can touch this one.
            std::unique_ptr<Controller> ctrl = controller.clone();
            SimResult r;
            {
                py::gil_scoped_release release;
                r = simulate(ref, *ctrl, robot, p0, dist, opt);
            }
            return result_dict(r);
        },
        py::arg("reference"), py::arg("controller"), py::arg("robot"), py::arg("initial_pose"),
        py::arg("disturbance") = py::none(), py::arg("runaway_bound") = 1e6);

    m.def(
        "evaluate_population",
        [](const std::vector<py::tuple>& scenarios, const Controller& prototype, const py::handle& gains,
           const RobotParams& robot, const std::string& window, const std::vector<double>& weights,
           double smoothness, double effort, double divergence_cost, double runaway_bound, int threads) {
            std::vector<Scenario> sc;
            for (std::size_t s = 0; s < scenarios.size(); ++s) {
                const py::tuple& t = scenarios[s];
                if (t.size() != 4)
                    throw py::value_error("scenario must be (reference, initial_pose, disturbance, weight)");
                Scenario x;
                x.reference = reference_from(t[0]);
                x.initial_pose = fpid_py::pose_from(t[1], "initial_pose");
                x.disturbance = disturbance_from(t[2], x.reference.size());
                x.weight = t[3].cast<double>();
                sc.push_back(std::move(x));
            }
            Array g = fpid_py::finite_array(gains, "gains");
            if (g.ndim() != 2 || static_cast<std::size_t>(g.shape(1)) != prototype.n_gains())
                throw py::value_error("gains must have shape (n, " + std::to_string(prototype.n_gains()) + ") for " +
                                      prototype.name() + ", got " + fpid_py::shape_str(g));
            if (weights.size() != 3)
                throw py::value_error("weights must be (w_x, w_y, w_theta), got " + std::to_string(weights.size()) +
                                      " values");
            check_threads(threads);
            CostOptions o;
            o.window = fpid_py::parse_enum(window, kWindow, "window");
            o.weight_x = weights[0];
            o.weight_y = weights[1];
            o.weight_theta = weights[2];
            o.smoothness = smoothness;
            o.effort = effort;
            o.divergence_cost = divergence_cost;
            o.runaway_bound = runaway_bound;
            o.threads = threads;
            const std::size_t n = static_cast<std::size_t>(g.shape(0));
            Array out(static_cast<py::ssize_t>(n));
            std::vector<double> c;
            const std::unique_ptr<Controller> proto = prototype.clone();
            {
                py::gil_scoped_release release;
                c = evaluate_population(sc, *proto, g.data(), n, proto->n_gains(), robot, o);
            }
            std::copy(c.begin(), c.end(), out.mutable_data());
            return out;
        },
        py::arg("scenarios"), py::arg("controller"), py::arg("gains"), py::arg("robot"), py::arg("window") = "paper",
        py::arg("weights") = std::vector<double>{1.0, 1.0, 1.0}, py::arg("smoothness") = 0.0, py::arg("effort") = 0.0,
        py::arg("divergence_cost") = std::numeric_limits<double>::infinity(), py::arg("runaway_bound") = 1e6,
        py::arg("threads") = 0);
}
