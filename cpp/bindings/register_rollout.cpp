#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>

#include "common.hpp"
#include "fpid/optimize/objective.hpp"
#include "fpid/rollout/batch.hpp"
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

// Every metric of a window by name: what Python reads from one rollout (a dict of floats) and from a batch (a dict
// of arrays, one value per run).
constexpr std::pair<const char*, double WindowMetrics::*> kMetricFields[] = {
    {"mse_x", &WindowMetrics::mse_x},
    {"mse_y", &WindowMetrics::mse_y},
    {"mse_theta", &WindowMetrics::mse_theta},
    {"mse_path", &WindowMetrics::mse_path},
    {"rmse_x", &WindowMetrics::rmse_x},
    {"rmse_y", &WindowMetrics::rmse_y},
    {"rmse_theta", &WindowMetrics::rmse_theta},
    {"max_abs_x", &WindowMetrics::max_abs_x},
    {"max_abs_y", &WindowMetrics::max_abs_y},
    {"max_abs_theta", &WindowMetrics::max_abs_theta},
    {"iae_x", &WindowMetrics::iae_x},
    {"iae_y", &WindowMetrics::iae_y},
    {"iae_theta", &WindowMetrics::iae_theta},
    {"ise_x", &WindowMetrics::ise_x},
    {"ise_y", &WindowMetrics::ise_y},
    {"ise_theta", &WindowMetrics::ise_theta},
    {"itae_x", &WindowMetrics::itae_x},
    {"itae_y", &WindowMetrics::itae_y},
    {"itae_theta", &WindowMetrics::itae_theta},
    {"effort", &WindowMetrics::effort},
    {"total_variation", &WindowMetrics::total_variation},
    {"max_wheel_speed", &WindowMetrics::max_wheel_speed},
    {"max_wheel_accel", &WindowMetrics::max_wheel_accel},
    {"saturated_fraction", &WindowMetrics::saturated_fraction},
    {"max_position_error", &WindowMetrics::max_position_error},
};
// The counts of a window, integers in Python.
constexpr std::pair<const char*, std::size_t WindowMetrics::*> kCountFields[] = {
    {"samples", &WindowMetrics::samples},
    {"over_limit_commands", &WindowMetrics::over_limit_commands},
};

py::dict metrics_dict(const WindowMetrics& m) {
    py::dict d;
    for (const auto& [name, field] : kCountFields) d[name] = m.*field;
    for (const auto& [name, field] : kMetricFields) d[name] = m.*field;
    return d;
}

// The lost-path thresholds as the Python keywords give them; checked by fpid::validate.
LostPath lost_from(double distance, double command_factor, double command_share) {
    LostPath l;
    l.distance = distance;
    l.command_factor = command_factor;
    l.command_share = command_share;
    return l;
}
const LostPath kLost{};

// {"after_first_update": {name: (n,) array}, "all_samples": ...} over the results of a batch.
py::dict batch_metrics(const std::vector<SimResult>& results) {
    const auto n = static_cast<py::ssize_t>(results.size());
    py::dict out;
    for (const auto& [wname, window] : kWindow) {
        py::dict d;
        for (const auto& [name, field] : kCountFields) {
            py::array_t<std::int64_t> counts(n);
            for (py::ssize_t i = 0; i < n; ++i)
                counts.mutable_data()[i] = static_cast<std::int64_t>(results[i].metrics.window(window).*field);
            d[name] = counts;
        }
        for (const auto& [name, field] : kMetricFields) {
            Array a(n);
            for (py::ssize_t i = 0; i < n; ++i) a.mutable_data()[i] = results[i].metrics.window(window).*field;
            d[name] = a;
        }
        out[wname] = d;
    }
    return out;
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
    d["lost"] = r.lost;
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
    std::optional<FlcTuning> tuning;  // rows carry the fuzzy system's parameters after the gains

    std::size_t n_columns() const { return prototype->n_gains() + (tuning ? tuning->map.size() : 0); }

    void validate() const {
        fpid::validate(robot);
        fpid::validate(options);
        if (scenarios.empty()) throw py::value_error("scenarios must not be empty");
        for (const Scenario& s : scenarios) {
            fpid::validate(s.reference, robot.dt);
            fpid_py::check_delay(s.robot ? *s.robot : robot, s.reference.size(), "robot");
            fpid::validate(s.disturbance, s.reference.size());
            if (!(std::isfinite(s.weight) && s.weight >= 0))
                throw py::value_error("scenario weight must be finite and >= 0, got " + std::to_string(s.weight));
        }
    }
    // threads < 0: the value given at construction. With `outcomes`: n x scenarios.size() of them written there.
    void evaluate(const double* X, std::size_t n, std::size_t d, double* f, int threads,
                  RolloutOutcome* outcomes = nullptr) const {
        CostOptions o = options;
        if (threads >= 0) o.threads = threads;
        std::vector<RolloutOutcome> out;
        const std::vector<double> c = evaluate_population(scenarios, *prototype, X, n, d, robot, o,
                                                          tuning ? &*tuning : nullptr, outcomes ? &out : nullptr);
        std::copy(c.begin(), c.end(), f);
        if (outcomes) std::copy(out.begin(), out.end(), outcomes);
    }
};

// A large population (10^4 candidates: a minute) is evaluated in blocks, and between blocks Python's signal
// handlers run, so Ctrl-C acts within one block. Call without the GIL. Returns the rows evaluated: n, or fewer
// when a handler raised, its exception then pending on this thread. Blocks never change a row's cost, and a
// population of at most kInterruptBlock rows is one block, balanced over the threads as before.
constexpr std::size_t kInterruptBlock = 256;

std::size_t evaluate_in_blocks(const PreparedCost& cost, const double* X, std::size_t n, std::size_t d, double* f,
                               int threads, RolloutOutcome* outcomes = nullptr) {
    for (std::size_t done = 0; done < n;) {
        const std::size_t m = std::min(kInterruptBlock, n - done);
        cost.evaluate(X + done * d, m, d, f + done, threads,
                      outcomes ? outcomes + done * cost.scenarios.size() : nullptr);
        done += m;
        if (done == n) break;
        py::gil_scoped_acquire gil;
        if (PyErr_CheckSignals() != 0) return done;
    }
    return n;
}

// The optimizers call the cost without the GIL, once per generation. On Ctrl-C the run stops cleanly with the
// rows already evaluated (StopRequest), and the interrupt is re-armed (PyErr_SetInterrupt) for the optimizer's
// binding to see when the run returns.
void evaluate_for_optimizer(const PreparedCost& cost, const double* X, std::size_t n, std::size_t d, double* f) {
    const std::size_t done = evaluate_in_blocks(cost, X, n, d, f, -1);
    if (done == n) return;
    py::gil_scoped_acquire gil;
    if (!PyErr_ExceptionMatches(PyExc_KeyboardInterrupt)) throw py::error_already_set();
    PyErr_Clear();
    PyErr_SetInterrupt();
    throw fpid::opt::StopRequest(done);
}

// A population's gain matrix, checked against the cost's columns, and the per-call thread count (-1: the cost's).
Array gain_rows(const PreparedCost& c, const py::handle& gains, int threads) {
    Array g = fpid_py::finite_array(gains, "gains");
    const std::size_t d = c.n_columns();
    if (g.ndim() != 2 || static_cast<std::size_t>(g.shape(1)) != d)
        throw py::value_error("gains must have shape (n, " + std::to_string(d) + ") for " + c.prototype->name() +
                              (c.tuning ? " and its fuzzy system's parameters" : "") + ", got " + fpid_py::shape_str(g));
    if (threads < -1) throw py::value_error("threads must be >= 0, got " + std::to_string(threads));
    return g;
}

void check_threads(int threads) {
    if (threads < 0) throw py::value_error("threads must be >= 0 (0 = all cores), got " + std::to_string(threads));
}

// fpid_core.tuning's PopulationCost: the scenarios and options checked and bound once, evaluated per population.
std::shared_ptr<PreparedCost> prepared_cost(const std::vector<py::tuple>& scenarios, const Controller& controller,
                                            const RobotParams& robot, const std::string& window,
                                            const std::vector<double>& weights, double smoothness, double effort,
                                            double divergence_cost, double runaway_bound, int threads,
                                            bool log_cells, const fpid::fuzzy::Engine* flc,
                                            const fpid::fuzzy::ParameterMap* flc_map,
                                            std::optional<double> lost_cost, double lost_distance,
                                            double lost_command_factor, double lost_command_share) {
    auto c = std::make_shared<PreparedCost>();
    if ((flc == nullptr) != (flc_map == nullptr)) throw py::value_error("flc and flc_map go together");
    if (flc) {
        if (!flc_map->fits(flc->spec()))
            throw py::value_error("flc_map was made for a system of another structure than flc");
        controller.clone()->use_flc(std::make_shared<const fpid::fuzzy::Engine>(*flc));
        c->tuning = FlcTuning{std::make_shared<const fpid::fuzzy::Engine>(*flc), *flc_map};
    }
    for (const py::tuple& t : scenarios) {
        if (t.size() != 4 && t.size() != 5)
            throw py::value_error("scenario must be (reference, initial_pose, disturbance, weight[, robot])");
        Scenario x;
        x.reference = reference_from(t[0]);
        x.initial_pose = fpid_py::pose_from(t[1], "initial_pose");
        x.disturbance = disturbance_from(t[2], x.reference.size());
        x.weight = t[3].cast<double>();
        if (t.size() == 5 && !t[4].is_none()) x.robot = t[4].cast<RobotParams>();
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
    o.lost_cost = lost_cost;
    o.lost = lost_from(lost_distance, lost_command_factor, lost_command_share);
    c->validate();
    return c;
}

// simulate (one rollout) and simulate_runs (a batch over robots, starts and disturbances).
void def_simulate(py::module_& m) {
    m.def(
        "simulate",
        [](const py::handle& reference, const Controller& controller, const RobotParams& robot,
           const py::handle& initial_pose, const py::handle& disturbance, double runaway_bound,
           double lost_distance, double lost_command_factor, double lost_command_share) {
            const Reference ref = reference_from(reference);
            const Pose p0 = fpid_py::pose_from(initial_pose, "initial_pose");
            const Disturbance dist = disturbance_from(disturbance, ref.size());
            fpid_py::check_delay(robot, ref.size(), "robot");
            SimOptions opt;
            opt.runaway_bound = runaway_bound;
            opt.lost = lost_from(lost_distance, lost_command_factor, lost_command_share);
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
        py::arg("disturbance") = py::none(), py::arg("runaway_bound") = 1e6,
        py::arg("lost_distance") = kLost.distance, py::arg("lost_command_factor") = kLost.command_factor,
        py::arg("lost_command_share") = kLost.command_share);

    m.def(
        "simulate_runs",
        [](const py::handle& reference, const Controller& controller, const std::vector<RobotParams>& robots,
           const py::handle& initial_poses, const std::vector<py::object>& disturbances, double runaway_bound,
           int threads, double lost_distance, double lost_command_factor, double lost_command_share) {
            const Reference ref = reference_from(reference);
            Array poses = fpid_py::finite_array(initial_poses, "initial_poses");
            const std::size_t n = robots.size();
            if (poses.ndim() != 2 || poses.shape(1) != 3 || static_cast<std::size_t>(poses.shape(0)) != n)
                throw py::value_error("initial_poses must have shape (" + std::to_string(n) + ", 3), got " +
                                      fpid_py::shape_str(poses));
            if (disturbances.size() != n)
                throw py::value_error("disturbances must have one entry (None or an (N+1, 2) array) per robot: " +
                                      std::to_string(n) + " robots, " + std::to_string(disturbances.size()) +
                                      " disturbances");
            std::vector<Run> runs(n);
            for (std::size_t i = 0; i < n; ++i) {
                fpid_py::check_delay(robots[i], ref.size(), "robots[" + std::to_string(i) + "]");
                runs[i].robot = robots[i];
                runs[i].initial_pose = {poses.data()[3 * i], poses.data()[3 * i + 1], poses.data()[3 * i + 2]};
                runs[i].disturbance = disturbance_from(disturbances[i], ref.size());
            }
            SimOptions opt;
            opt.runaway_bound = runaway_bound;
            opt.lost = lost_from(lost_distance, lost_command_factor, lost_command_share);
            std::vector<SimResult> results;
            {
                py::gil_scoped_release release;
                results = simulate_runs(ref, controller, runs, opt, threads);
            }
            py::array_t<bool> diverged(static_cast<py::ssize_t>(n)), lost(static_cast<py::ssize_t>(n));
            for (std::size_t i = 0; i < n; ++i) {
                diverged.mutable_data()[i] = results[i].diverged;
                lost.mutable_data()[i] = results[i].lost;
            }
            py::dict d;
            d["diverged"] = diverged;
            d["lost"] = lost;
            d["metrics"] = batch_metrics(results);
            return d;
        },
        py::arg("reference"), py::arg("controller"), py::arg("robots"), py::arg("initial_poses"),
        py::arg("disturbances"), py::arg("runaway_bound") = 1e6, py::arg("threads") = 0,
        py::arg("lost_distance") = kLost.distance, py::arg("lost_command_factor") = kLost.command_factor,
        py::arg("lost_command_share") = kLost.command_share);
}

void def_external_plant(py::module_& m) {
    // For a plant stepped outside the core (fpid_core.plant.mujoco): the reference checks simulate() makes, and the
    // metrics and lost verdict of its records, by the same accumulator, so a dynamic rollout is scored as a
    // kinematic one is.
    m.def(
        "check_reference",
        [](const py::handle& reference, double dt) { validate(reference_from(reference), dt); },
        py::arg("reference"), py::arg("dt"));

    m.def(
        "rollout_metrics",
        [](double t0, double dt, const py::handle& t, const py::handle& error, const py::handle& commanded,
           const py::array_t<bool, py::array::c_style | py::array::forcecast>& saturated, bool diverged,
           double wheel_speed_limit, double lost_distance, double lost_command_factor, double lost_command_share) {
            const Array tt = fpid_py::finite_array(t, "t"), e = Array::ensure(error), u = Array::ensure(commanded);
            if (!e || !u) throw py::type_error("error and commanded must be arrays of numbers");
            const auto n = tt.ndim() == 1 ? tt.shape(0) : -1;
            if (n < 0 || e.ndim() != 2 || e.shape(0) != n || e.shape(1) != 3 || u.ndim() != 2 || u.shape(0) != n ||
                u.shape(1) != 2 || saturated.ndim() != 1 || saturated.shape(0) != n)
                throw py::value_error("rollout_metrics: t (n,), error (n, 3), commanded (n, 2) and saturated (n,) must "
                                      "agree; got " + fpid_py::shape_str(tt) + ", " + fpid_py::shape_str(e) + ", " +
                                      fpid_py::shape_str(u));
            const LostPath l = lost_from(lost_distance, lost_command_factor, lost_command_share);
            validate(l);
            MetricsAccumulator acc(dt, t0, lost_command_limit(l, wheel_speed_limit));
            for (py::ssize_t k = 0; k < n; ++k)
                acc.add(static_cast<std::size_t>(k), tt.data()[k], e.data() + 3 * k, u.data() + 2 * k, saturated.data()[k]);
            const Metrics metrics = acc.finish(diverged);
            py::dict d, windows;
            windows["after_first_update"] = metrics_dict(metrics.after_first_update);
            windows["all_samples"] = metrics_dict(metrics.all_samples);
            d["metrics"] = windows;
            d["lost"] = lost(metrics, diverged, l);
            return d;
        },
        py::arg("t0"), py::arg("dt"), py::arg("t"), py::arg("error"), py::arg("commanded"), py::arg("saturated"),
        py::arg("diverged"), py::arg("wheel_speed_limit"), py::arg("lost_distance") = kLost.distance,
        py::arg("lost_command_factor") = kLost.command_factor, py::arg("lost_command_share") = kLost.command_share);
}

// A population's costs (and its per-scenario outcomes) in one call without the GIL, and the optimizers'
// native objective.
void def_population_cost(py::module_& m) {
    py::class_<PreparedCost, std::shared_ptr<PreparedCost>>(m, "PopulationCost")
        .def(py::init(&prepared_cost),
             py::arg("scenarios"), py::arg("controller"), py::arg("robot"), py::arg("window") = "after_first_update",
             py::arg("weights") = std::vector<double>{1.0, 1.0, 1.0}, py::arg("smoothness") = 0.0,
             py::arg("effort") = 0.0, py::arg("divergence_cost") = std::numeric_limits<double>::infinity(),
             py::arg("runaway_bound") = 1e6, py::arg("threads") = 0, py::arg("log_cells") = false,
             py::arg("flc") = nullptr, py::arg("flc_map") = nullptr, py::arg("lost_cost") = py::none(),
             py::arg("lost_distance") = kLost.distance, py::arg("lost_command_factor") = kLost.command_factor,
             py::arg("lost_command_share") = kLost.command_share)
        .def_property_readonly("n_gains", [](const PreparedCost& c) { return c.prototype->n_gains(); })
        .def_property_readonly("n_columns", &PreparedCost::n_columns)
        .def(
            "__call__",
            [](const PreparedCost& c, const py::handle& gains, int threads) {
                const Array g = gain_rows(c, gains, threads);
                const std::size_t n = static_cast<std::size_t>(g.shape(0)), d = c.n_columns();
                Array out(static_cast<py::ssize_t>(n));
                double* f = out.mutable_data();
                const double* x = g.data();
                std::size_t done;
                {
                    py::gil_scoped_release release;
                    done = evaluate_in_blocks(c, x, n, d, f, threads);
                }
                if (done < n) throw py::error_already_set();  // Ctrl-C: KeyboardInterrupt
                return out;
            },
            py::arg("gains"), py::arg("threads") = -1)
        .def(
            "outcomes",
            [](const PreparedCost& c, const py::handle& gains, int threads) {
                const Array g = gain_rows(c, gains, threads);
                const std::size_t n = static_cast<std::size_t>(g.shape(0)), d = c.n_columns(), s = c.scenarios.size();
                Array cost(static_cast<py::ssize_t>(n));
                std::vector<RolloutOutcome> out(n * s);
                std::size_t done;
                {
                    py::gil_scoped_release release;
                    done = evaluate_in_blocks(c, g.data(), n, d, cost.mutable_data(), threads, out.data());
                }
                if (done < n) throw py::error_already_set();  // Ctrl-C: KeyboardInterrupt
                const std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(s)};
                py::array_t<bool> diverged(shape), lost(shape);
                py::array_t<std::int64_t> over(shape);
                Array peak(shape);
                for (std::size_t i = 0; i < n * s; ++i) {
                    diverged.mutable_data()[i] = out[i].diverged;
                    lost.mutable_data()[i] = out[i].lost;
                    peak.mutable_data()[i] = out[i].max_position_error;
                    over.mutable_data()[i] = static_cast<std::int64_t>(out[i].over_limit_commands);
                }
                py::dict r;
                r["cost"] = cost;
                r["diverged"] = diverged;
                r["lost"] = lost;
                r["max_position_error"] = peak;
                r["over_limit_commands"] = over;
                return r;
            },
            py::arg("gains"), py::arg("threads") = -1)
        // The optimizers' native-objective protocol: a capsule owning a BatchObjective that keeps this cost
        // alive and never touches Python, so a whole tuning run goes without the GIL.
        .def("_batch_objective", [](const std::shared_ptr<PreparedCost>& self) {
            auto* f = new BatchObjective([self](const double* X, std::size_t n, std::size_t d, double* out) {
                evaluate_for_optimizer(*self, X, n, d, out);
            });
            return py::capsule(f, kBatchCapsule, [](void* p) { delete static_cast<BatchObjective*>(p); });
        });
}

}  // namespace

void register_rollout(py::module_& m) {
    // The defaults of fpid::LostPath, so the Python signatures take them from the one place they are set.
    py::dict lost_defaults;
    lost_defaults["lost_distance"] = kLost.distance;
    lost_defaults["lost_command_factor"] = kLost.command_factor;
    lost_defaults["lost_command_share"] = kLost.command_share;
    m.attr("lost_path_defaults") = lost_defaults;

    def_simulate(m);
    def_external_plant(m);
    def_population_cost(m);
}
