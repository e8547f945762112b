#include <pybind11/stl.h>

#include <cmath>
#include <functional>
#include <limits>
#include <memory>

#include "common.hpp"
#include "fpid/rollout/population.hpp"
#include "fpid/rollout/rollout.hpp"
#include "robot_common.hpp"

namespace py = pybind11;
using fpid_py::Array;
using namespace fpid;

namespace {

const std::pair<const char*, Window> kWindow[] = {{"after_first_update", Window::after_first_update}, {"all_samples", Window::all_samples}};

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
    d["max_wheel_speed"] = m.max_wheel_speed;
    d["max_wheel_accel"] = m.max_wheel_accel;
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
    m["after_first_update"] = metrics_dict(r.metrics.after_first_update);
    m["all_samples"] = metrics_dict(r.metrics.all_samples);
    d["metrics"] = m;
    return d;
}

// Same type as fpid::opt::BatchObjective (optimizers): f[i] = cost of row i of the n x d matrix X.
using BatchObjective = std::function<void(const double* X, std::size_t n, std::size_t d, double* f)>;
constexpr const char* kBatchCapsule = "fpid.BatchObjective";

// Scenarios converted once; evaluated many times (an optimizer calls it once per generation).
struct PreparedCost {
    std::vector<Scenario> scenarios;
    std::shared_ptr<const Controller> prototype;
    RobotParams robot;
    CostOptions options;

    void validate() const {
        fpid::validate(robot);
        fpid::validate(options);
        if (scenarios.empty()) throw py::value_error("scenarios must not be empty");
        for (const Scenario& s : scenarios) {
            fpid::validate(s.reference, robot.dt);
            fpid::validate(s.disturbance, s.reference.size());
            if (!(std::isfinite(s.weight) && s.weight >= 0))
                throw py::value_error("scenario weight must be finite and >= 0, got " + std::to_string(s.weight));
        }
    }
    // threads < 0: the value given at construction.
    void evaluate(const double* X, std::size_t n, std::size_t d, double* f, int threads) const {
        CostOptions o = options;
        if (threads >= 0) o.threads = threads;
        const std::vector<double> c = evaluate_population(scenarios, *prototype, X, n, d, robot, o);
        std::copy(c.begin(), c.end(), f);
    }
};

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

    py::class_<PreparedCost, std::shared_ptr<PreparedCost>>(m, "PopulationCost")
        .def(py::init([](const std::vector<py::tuple>& scenarios, const Controller& controller, const RobotParams& robot,
                         const std::string& window, const std::vector<double>& weights, double smoothness,
                         double effort, double divergence_cost, double runaway_bound, int threads, bool log_cells) {
                 auto c = std::make_shared<PreparedCost>();
                 for (const py::tuple& t : scenarios) {
                     if (t.size() != 4)
                         throw py::value_error("scenario must be (reference, initial_pose, disturbance, weight)");
                     Scenario x;
                     x.reference = reference_from(t[0]);
                     x.initial_pose = fpid_py::pose_from(t[1], "initial_pose");
                     x.disturbance = disturbance_from(t[2], x.reference.size());
                     x.weight = t[3].cast<double>();
                     c->scenarios.push_back(std::move(x));
                 }
                 c->prototype = controller.clone();
                 c->robot = robot;
                 if (weights.size() != 3)
                     throw py::value_error("weights must be (w_x, w_y, w_theta), got " + std::to_string(weights.size()) +
                                           " values");
                 check_threads(threads);
                 CostOptions& o = c->options;
                 o.window = fpid_py::parse_enum(window, kWindow, "window");
                 o.weight_x = weights[0];
                 o.weight_y = weights[1];
                 o.weight_theta = weights[2];
                 o.smoothness = smoothness;
                 o.effort = effort;
                 o.divergence_cost = divergence_cost;
                 o.runaway_bound = runaway_bound;
                 o.threads = threads;
                 o.log_cells = log_cells;
                 c->validate();
                 return c;
             }),
             py::arg("scenarios"), py::arg("controller"), py::arg("robot"), py::arg("window") = "after_first_update",
             py::arg("weights") = std::vector<double>{1.0, 1.0, 1.0}, py::arg("smoothness") = 0.0,
             py::arg("effort") = 0.0, py::arg("divergence_cost") = std::numeric_limits<double>::infinity(),
             py::arg("runaway_bound") = 1e6, py::arg("threads") = 0, py::arg("log_cells") = false)
        .def_property_readonly("n_gains", [](const PreparedCost& c) { return c.prototype->n_gains(); })
        .def(
            "__call__",
            [](const PreparedCost& c, const py::handle& gains, int threads) {
                Array g = fpid_py::finite_array(gains, "gains");
                const std::size_t d = c.prototype->n_gains();
                if (g.ndim() != 2 || static_cast<std::size_t>(g.shape(1)) != d)
                    throw py::value_error("gains must have shape (n, " + std::to_string(d) + ") for " +
                                          c.prototype->name() + ", got " + fpid_py::shape_str(g));
                if (threads < -1) throw py::value_error("threads must be >= 0, got " + std::to_string(threads));
                const std::size_t n = static_cast<std::size_t>(g.shape(0));
                Array out(static_cast<py::ssize_t>(n));
                double* f = out.mutable_data();
                const double* x = g.data();
                {
                    py::gil_scoped_release release;
                    c.evaluate(x, n, d, f, threads);
                }
                return out;
            },
            py::arg("gains"), py::arg("threads") = -1)
        // The optimizers' native-objective protocol: a capsule owning a BatchObjective that keeps this cost
        // alive and never touches Python, so a whole tuning run goes without the GIL.
        .def("_batch_objective", [](const std::shared_ptr<PreparedCost>& self) {
            auto* f = new BatchObjective([self](const double* X, std::size_t n, std::size_t d, double* out) {
                self->evaluate(X, n, d, out, -1);
            });
            return py::capsule(f, kBatchCapsule, [](void* p) { delete static_cast<BatchObjective*>(p); });
        });
}
