// Tracking controllers for the differential-drive robot: the paper's fuzzy PI+PD (six blocks), a linear PID
// with the same structure, and Kanayama's kinematic controller.
//
// Every controller is a small state machine: setup() binds the sampling interval and wheel geometry,
// reset() clears the state, step() maps one measurement to wheel speeds. One object serves any number of
// rollouts; clone() gives an independent copy (for threads). step() does not allocate.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "fpid/fuzzy/engine.hpp"
#include "fpid/fuzzy/flc.hpp"
#include "fpid/plant/robot.hpp"

namespace fpid {

// What a controller needs to know about the plant. The wheel limits are the robot's specification (what its
// motors can do), which an integrating controller's anti-windup holds its integrators against; inf = none.
// The actuation delay and the integration reading are the robot's too: a disturbance observer (LoopOptions)
// models the motors with that delay and turns a measured change of pose into wheel speeds under that reading.
// Slip, radius and track mismatch are not in it: they are what an observer sees as disturbance.
struct ControlContext {
    double dt = 0.1;          // [s], > 0
    double half_track = 0.1;  // L [m], > 0
    WheelSign wheel_sign = WheelSign::left_minus_right;
    double wheel_speed_limit = std::numeric_limits<double>::infinity();  // [m/s], > 0
    double wheel_accel_limit = std::numeric_limits<double>::infinity();  // [m/s^2], > 0
    int delay_steps = 0;  // known actuation delay [samples], >= 0
    Integration integration = Integration::heading_first;
};

// One sample k: the pose the controller sees (possibly noisy) and the reference at t_k.
struct ControlInput {
    double t = 0.0;   // [s]
    Pose pose;        // measured robot pose
    Pose reference;   // reference pose
    double v_r = 0.0;      // reference linear speed [m/s]
    double omega_r = 0.0;  // reference angular speed [rad/s]
};

// robot: e1 = cos(th) dx + sin(th) dy, e2 = -sin(th) dx + cos(th) dy, e3 = wrap(theta_r - theta);
// global: (dx, dy, wrap(theta_r - theta)); dx = x_r - x, dy = y_r - y.
enum class ErrorFrame { robot, global };

const char* to_string(ErrorFrame f);
void tracking_errors(const ControlInput& in, ErrorFrame frame, double e[3]);

class Controller {
public:
    virtual ~Controller() = default;
    virtual const char* name() const = 0;
    virtual std::size_t n_gains() const = 0;
    // Throws std::invalid_argument on a wrong count or a non-finite value (state is left unchanged).
    virtual void set_gains(const double* gains, std::size_t n) = 0;
    virtual void get_gains(double* out) const = 0;
    virtual void reset() = 0;
    virtual WheelSpeeds step(const ControlInput& in) = 0;
    virtual std::unique_ptr<Controller> clone() const = 0;
    // A controller built on a fuzzy system runs `flc` instead, in every block (e.g. a system a search changes in
    // place between rollouts); call reset() before the next rollout. Throws std::invalid_argument for a
    // controller without a fuzzy system, or a system of another shape.
    virtual void use_flc(std::shared_ptr<const fuzzy::Flc> flc);

    // Throws std::invalid_argument on dt <= 0, half_track <= 0, a wheel limit that is not > 0 (inf allowed) or a
    // negative delay.
    void setup(const ControlContext& ctx);
    const ControlContext& context() const { return ctx_; }

protected:
    ControlContext ctx_;
};

// How an integrating controller (FuzzyPID, LinearPID) keeps its integrators from winding up while a wheel
// command is beyond what the motor can reach this step. The controller runs its own copy of the motor model of
// fpid/plant/robot.hpp with the context's known limits (from rest: m_k = clip(m_{k-1} + clip(u_k - m_{k-1},
// +-accel dt), +-speed)), so "beyond" means outside [m_{k-1} - accel dt, m_{k-1} + accel dt] clipped to
// +-speed. With either mode on, the command sent is clipped to +-wheel_speed_limit.
//   none              the integrators always integrate (the paper's controller);
//   clamping          conditional integration: an integrator whose increment would push a saturated wheel
//                     further out holds its value this step;
//   back_calculation  every integrator integrates, then the wheel's integral terms are pulled back towards
//                     the reachable command with time constant tracking_time: d(I term)/dt += (sat(u) - u) / Tt,
//                     shared equally by the integral terms acting on that wheel.
enum class AntiWindup { none, clamping, back_calculation };
const char* to_string(AntiWindup a);

// Options of the six-loop controllers beyond the paper's structure; the defaults are the paper's controller.
struct LoopOptions {
    AntiWindup anti_windup = AntiWindup::none;
    double tracking_time = 1.0;  // Tt [s] of back_calculation, > 0
    // Lateral convergence: the heading loops track theta_r + atan(lateral_gain e2) instead of theta_r, with e2
    // the lateral error in the robot frame (whatever the error frame of the position loops). A robot beside the
    // path then turns towards it; 1 / lateral_gain is the look-ahead distance [m]. 0 = off (the paper's).
    double lateral_gain = 0.0;  // [1/m], >= 0
    // Kanayama base: the feed-forward term becomes Kanayama's law (class Kanayama below) with base_gains =
    // (kx [1/s], ky [1/m^2], ktheta [1/m]) on the robot-frame errors, and the blocks add their correction on
    // top of it, so with every block at zero the controller is Kanayama's. Needs feed-forward on. Off = the
    // reference speeds (v_r, omega_r) are fed forward as they are.
    bool kanayama_base = false;
    std::array<double, 3> base_gains = {0.0, 0.0, 0.0};  // finite, >= 0
    // Wheel-speed disturbance observer (detail::WheelObserver): each step the change of the measured pose over
    // the last period is turned into the wheel speeds that moved it, the speeds the controller's copy of the
    // motors (with the context's limits and delay) says were applied are subtracted, and the difference, low-
    // passed as d += observer_gain (difference - d), is subtracted from the next command. What the robot does
    // that its model does not (a wheel disturbance, slip, a radius or track mismatch) is then cancelled within
    // a step or two instead of being left to the integrators. observer_lead extrapolates the estimate one step
    // (d + (d - d_prev)), since it is one period old when it acts. 0 = off (the paper's).
    double observer_gain = 0.0;  // in [0, 1]
    bool observer_lead = false;
    // Integrators that forget a transient, so that what the PI branches learnt from a start offset does not stay
    // in them for the rest of the run. integral_leak: each step the integral is first multiplied by
    // 1 / (1 + integral_leak dt) (a backward-Euler leak, time constant 1 / integral_leak [s]; always in (0, 1],
    // exact arithmetic, so the generated C gives the same bits). integral_band: conditional integration, no
    // integrator integrates while the robot is farther than integral_band from its reference point
    // (|(x_r - x, y_r - y)| > integral_band; back-calculation still pulls them back from a saturated wheel).
    // 0 = off for both (the paper's integrators).
    double integral_leak = 0.0;  // [1/s], finite, >= 0
    double integral_band = 0.0;  // [m], finite, >= 0
};
// Throws std::invalid_argument naming the field ("lateral_gain must be finite and >= 0, got -1").
void validate(const LoopOptions& o);

// Kanayama et al. (1990), robot-frame errors e = (e1, e2, e3):
//   v = v_r cos(e3) + kx e1,  omega = omega_r + v_r (ky e2 + ktheta sin(e3)), mapped to wheels (L, R).
WheelSpeeds kanayama_law(const ControlInput& in, const ControlContext& ctx, double kx, double ky, double ktheta);

// The paper FLC (Table 1) compiled with inputs clamped to their range, 101 linspace samples: shared, immutable.
std::shared_ptr<const fuzzy::Engine> paper_flc_engine();

struct PIPDGains {
    double Ke = 1.0;     // error scaling
    double Kd = 0.0;     // change-of-error scaling [s]
    double alpha = 0.0;  // PI branch (integral of the FLC output) [1/s]
    double beta = 1.0;   // PD branch (FLC output)
};

// Fuzzy PI+PD block (docs/conventions.md; MathWorks' Fuzzy PID structure):
//   E = sat(Ke e), CE = sat(Kd (e_k - e_{k-1}) / dt), uf = FLC(E, CE), u_k = alpha sum_{i<=k} uf_i dt + beta uf_k.
// sat clips to the FLC input's range ([-1, 1] for the paper FLC). At the first step after reset() the previous
// error is taken equal to the current one, so CE = 0: there is no derivative kick from an unknown past.
class FuzzyPIPD {
public:
    FuzzyPIPD() = default;
    // flc: any kind (fpid/fuzzy/flc.hpp), 2 inputs (E, CE), 1 output; throws std::invalid_argument otherwise.
    FuzzyPIPD(std::shared_ptr<const fuzzy::Flc> flc, PIPDGains gains);

    void reset() {
        e_prev_ = 0.0;
        integral_ = 0.0;
        first_ = true;
    }
    double step(double e, double dt) {
        const double u = propose(e, dt);
        commit();
        return u;
    }
    // step() in two halves, so a controller can hold the integrator back: propose() evaluates the FLC and
    // returns the output with this step's increment integrated, without keeping it; commit() keeps the
    // increment. Without commit() the step's output is integral_term() + proportional_term().
    double propose(double e, double dt);
    // propose() in two halves around the FLC, for a caller that evaluates several blocks' FLC inputs in one call:
    // flc_input() takes the error and writes the FLC's two inputs, propose_output() takes the FLC's output.
    void flc_input(double e, double dt, double x[2]);
    // keep: the factor the committed integral is multiplied by first (LoopOptions::integral_leak; 1 = no leak);
    // hold: this step does not integrate at all (LoopOptions::integral_band), so commit() changes nothing.
    double propose_output(double uf, double dt, double keep = 1.0, bool hold = false);
    double evaluate_flc(const double x[2]) const;  // the block's FLC on its two inputs
    void commit() { integral_ = pending_; }
    double integral_term() const { return g_.alpha * integral_; }  // alpha sum uf dt, committed part
    double proportional_term() const { return g_.beta * uf_; }
    double increment() const { return g_.alpha * (pending_ - integral_); }  // what commit() adds to the output
    // Moves the committed integral term by du (back-calculation); no effect when alpha = 0.
    void correct_integral_term(double du) {
        if (g_.alpha != 0.0) integral_ += du / g_.alpha;
    }

    const PIPDGains& gains() const { return g_; }
    void set_gains(const PIPDGains& g) { g_ = g; }
    const fuzzy::Flc& flc() const { return *flc_; }
    double last_uf() const { return uf_; }

private:
    std::shared_ptr<const fuzzy::Flc> flc_;
    PIPDGains g_;
    double lo_[2] = {-1, -1}, hi_[2] = {1, 1};
    double e_prev_ = 0.0, integral_ = 0.0, pending_ = 0.0, uf_ = 0.0;
    bool first_ = true;
};

namespace detail {
// The controllers' copy of the motor model and the limits it knows (ControlContext), per wheel.
struct WheelGuard {
    double motor[2] = {0.0, 0.0};  // modelled motor speeds [m/s], from rest

    void reset() { motor[0] = motor[1] = 0.0; }
    // The command range the motor can reach this step: [lo, hi] for wheel w.
    void reachable(const ControlContext& c, int w, double& lo, double& hi) const;
    // Clips u to +-speed limit and advances the motor model with it.
    double send(const ControlContext& c, int w, double u);
};

// The disturbance observer of LoopOptions::observer_gain. Its copy of the motors runs the commands sent through
// the context's delay, rate and speed limits, as fpid/plant/robot.hpp's actuation chain does before slip and
// disturbance. reset() sizes the delay line (the only allocation); the other calls do not allocate.
class WheelObserver {
public:
    void reset(const ControlContext& c);
    // Updates the estimate from the pose measured now (the first call after reset() only keeps it).
    void observe(const ControlContext& c, const Pose& measured, double gain);
    // What to subtract from wheel w's command [m/s].
    double compensation(int w, bool lead) const { return lead ? 2.0 * est_[w] - prev_[w] : est_[w]; }
    // The commands [m/s] sent this step enter the motor copy.
    void sent(const ControlContext& c, const double u[2]);

private:
    Pose last_;
    bool has_last_ = false;
    double motor_[2] = {0.0, 0.0};  // modelled motor speeds over the step now under way [m/s]
    double est_[2] = {0.0, 0.0}, prev_[2] = {0.0, 0.0};
    std::vector<double> line_;  // commands not yet applied, 2 per sample of delay, oldest first (ring)
    std::size_t head_ = 0;
};
}  // namespace detail

// Six-block tracking controller. Block b = 2 j + w for error j in (e_x, e_y, e_theta) = (e1, e2, e3) and wheel
// w in (L, R): blocks are (x,L), (x,R), (y,L), (y,R), (theta,L), (theta,R). The 24 gains are block-major:
// gains[4 b + 0..3] = Ke, Kd, alpha, beta of block b. vL = sum_j u_(j,L), vR = sum_j u_(j,R), plus, with
// feed-forward, the reference body speeds (v_r, omega_r) mapped to wheels through the wheel-sign convention.
// The blocks drive the wheels directly, so gains tuned under one wheel sign act identically under the other
// with the L and R blocks swapped.
class FuzzyPID final : public Controller {
public:
    static constexpr std::size_t kBlocks = 6, kGains = 24;
    // flc: one FLC per block, of any kind (fpid/fuzzy/flc.hpp; all may be the same object); the second form runs
    // one FLC in all six.
    // options: anti-windup and lateral convergence (LoopOptions); throws std::invalid_argument on bad ones.
    FuzzyPID(std::array<std::shared_ptr<const fuzzy::Flc>, kBlocks> flc, const double* gains,
             ErrorFrame frame = ErrorFrame::robot, bool feedforward = false, const LoopOptions& options = {});
    FuzzyPID(std::shared_ptr<const fuzzy::Flc> flc, const double* gains, ErrorFrame frame = ErrorFrame::robot,
             bool feedforward = false, const LoopOptions& options = {});

    const char* name() const override { return "FuzzyPID"; }
    std::size_t n_gains() const override { return kGains; }
    void set_gains(const double* gains, std::size_t n) override;
    void get_gains(double* out) const override;
    void reset() override;
    WheelSpeeds step(const ControlInput& in) override;
    std::unique_ptr<Controller> clone() const override { return std::make_unique<FuzzyPID>(*this); }
    void use_flc(std::shared_ptr<const fuzzy::Flc> flc) override;

    ErrorFrame error_frame() const { return frame_; }
    bool feedforward() const { return feedforward_; }
    const LoopOptions& options() const { return opt_; }
    const FuzzyPIPD& block(std::size_t b) const { return blocks_[b]; }

    // step() in two halves around the six FLC inferences, for a caller that evaluates the inferences of many
    // controllers in one call (rollout/lockstep.cpp): flc_inputs() writes block b's FLC inputs to x[2b], x[2b + 1];
    // finish_step() takes uf[b] = that FLC's output and returns what step() returns.
    void flc_inputs(const ControlInput& in, double x[2 * kBlocks]);
    WheelSpeeds finish_step(const ControlInput& in, const double uf[kBlocks]);
    // The type-1 FLC all six blocks run (step() then makes their six inferences one Engine::evaluate_many call),
    // or null when they run different ones or another kind.
    const fuzzy::Engine* shared_flc() const { return shared_; }

private:
    void find_shared();  // shared_ from the blocks, whenever their FLCs change

    std::array<FuzzyPIPD, kBlocks> blocks_;
    const fuzzy::Engine* shared_ = nullptr;  // owned by the blocks' FLC pointers, which a copy shares
    ErrorFrame frame_;
    bool feedforward_;
    LoopOptions opt_;
    detail::WheelGuard guard_;
    detail::WheelObserver observer_;
};

// Linear PID with the same six loops: u = kp e + ki sum_{i<=k} e_i dt + kd (e_k - e_{k-1}) / dt, with the
// derivative 0 at the first step. 18 gains block-major: gains[3 b + 0..2] = kp, ki, kd of block b (block order
// as FuzzyPID).
class LinearPID final : public Controller {
public:
    static constexpr std::size_t kBlocks = 6, kGains = 18;
    explicit LinearPID(const double* gains, ErrorFrame frame = ErrorFrame::robot, bool feedforward = false,
                       const LoopOptions& options = {});

    const char* name() const override { return "LinearPID"; }
    std::size_t n_gains() const override { return kGains; }
    void set_gains(const double* gains, std::size_t n) override;
    void get_gains(double* out) const override;
    void reset() override;
    WheelSpeeds step(const ControlInput& in) override;
    std::unique_ptr<Controller> clone() const override { return std::make_unique<LinearPID>(*this); }

    ErrorFrame error_frame() const { return frame_; }
    bool feedforward() const { return feedforward_; }
    const LoopOptions& options() const { return opt_; }

private:
    double k_[kGains];
    double e_prev_[3] = {0, 0, 0}, integral_[3] = {0, 0, 0};
    bool first_ = true;
    ErrorFrame frame_;
    bool feedforward_;
    LoopOptions opt_;
    detail::WheelGuard guard_;
    detail::WheelObserver observer_;
};

// Kanayama's kinematic controller (kanayama_law). Gains [kx, ky, ktheta] in [1/s], [1/m^2], [1/m]. Stateless.
class Kanayama final : public Controller {
public:
    static constexpr std::size_t kGains = 3;
    Kanayama(double kx = 10.0, double ky = 64.0, double ktheta = 16.0);

    const char* name() const override { return "Kanayama"; }
    std::size_t n_gains() const override { return kGains; }
    void set_gains(const double* gains, std::size_t n) override;
    void get_gains(double* out) const override;
    void reset() override {}
    WheelSpeeds step(const ControlInput& in) override;
    std::unique_ptr<Controller> clone() const override { return std::make_unique<Kanayama>(*this); }

private:
    double kx_ = 0.0, ky_ = 0.0, ktheta_ = 0.0;
};


// A controller written in C and called through function pointers: the code fpid_core.codegen generates
// (NAME_init, NAME_step), or any C code with the same signatures. The state is an opaque block of
// state_size bytes owned by this object and copied by clone(), so the C code must keep all of its state in that
// block (no pointers into it, no globals): then clones are independent and may run on different threads.
// pose = (x [m], y [m], theta [rad]), ref = (x_r, y_r, theta_r, v_r [m/s], omega_r [rad/s]), wheels = (vL, vR)
// [m/s]; wheel_sign is +1 for WheelSign::left_minus_right (turning with vL - vR), -1 for the standard one. init returns
// 0 when it accepts (dt, half_track, wheel_sign). With single_precision every real argument is a float.
struct CControllerFunctions {
    // Addresses of the C functions (0 = missing); init also clears the state, so no separate reset is needed.
    std::uintptr_t init = 0;  // int (*)(void* state, real dt, real half_track, int wheel_sign)
    std::uintptr_t step = 0;  // void (*)(void* state, const real pose[3], const real ref[5], real wheels[2])
    std::size_t state_size = 0;  // bytes, > 0
    bool single_precision = false;
};

class CController final : public Controller {
public:
    // Throws std::invalid_argument on a null function or state_size 0.
    explicit CController(const CControllerFunctions& functions);

    const char* name() const override { return "CController"; }
    std::size_t n_gains() const override { return 0; }
    void set_gains(const double* gains, std::size_t n) override;  // only n = 0: the gains are compiled in
    void get_gains(double*) const override {}
    // Calls init with the context bound by setup() (which clears the state too). Throws std::invalid_argument
    // when init refuses the context.
    void reset() override;
    WheelSpeeds step(const ControlInput& in) override;
    std::unique_ptr<Controller> clone() const override { return std::make_unique<CController>(*this); }

private:
    CControllerFunctions f_;
    std::vector<double> state_;  // doubles, so the block is aligned for any C struct of doubles, floats and ints
};

}  // namespace fpid
