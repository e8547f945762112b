"""A tracking controller as C: a state struct, ``NAME_init``, ``NAME_reset`` and ``NAME_step``, as the core steps it.

The step follows cpp/src/control/controllers.cpp operation by operation: the tracking errors (robot or global
frame, heading error wrapped to (-pi, pi] with remainder), then per block of a FuzzyPID
``E = clip(Ke e)``, ``CE = clip(Kd (e - e_prev) / dt)`` (0 at the first step), ``uf = FLC(E, CE)``,
``u = alpha sum(uf dt) + beta uf``, the L blocks summed into vL and the R blocks into vR in block order, and the
feed-forward of the reference speeds through the wheel sign.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

from ..control import PID, FuzzyPID, Kanayama
from ..control.base import BLOCKS, KANAYAMA_GAIN_NAMES, Controller, LoopController
from ..control.compiled import systems_of
from ..plant.robot import Robot
from ..fuzzy import FIS
from ..fuzzy.type2 import refuse_type2
from . import _c
from .fis import FisSettings, chunk, describe, support
from .table import DEFAULT_GRID, Table, checked_form, checked_grid, table_chunk

# pi as the core spells it (cpp/src/plant/robot.cpp); a double literal rounds it to the same number.
_PI = "3.14159265358979323846"


def _errors(frame: str, R: str, F: str, real: _c.Real, e: str = "e") -> str:
    two = real.lit(2.0)
    pi = _PI + ("" if real.precision == "double" else "f")
    wrap = f"""    {{
        /* wrap(theta_r - theta) to (-pi, pi]: remainder is exact and lands in [-pi, pi] */
        const {R} r = remainder{F}(ref[2] - pose[2], {two} * {pi});
        {e}[2] = r <= -{pi} ? r + {two} * {pi} : r;
    }}"""
    if frame == "global":
        return f"""    {e}[0] = ref[0] - pose[0];
    {e}[1] = ref[1] - pose[1];
{wrap}"""
    return f"""    {{
        const {R} dx = ref[0] - pose[0], dy = ref[1] - pose[1];
        const {R} c = cos{F}(pose[2]), sn = sin{F}(pose[2]);
        {e}[0] = c * dx + sn * dy;
        {e}[1] = -sn * dx + c * dy;
    }}
{wrap}"""


def _kanayama_law(gains: Sequence[float], real: _c.Real, e: str, out: tuple[str, str]) -> str:
    # Kanayama's law on the robot-frame errors `e`, as wheel speeds into out = (left, right), operation by
    # operation as fpid::kanayama_law.
    R, F = real.type, real.fn
    kx, ky, kt = (real.lit(float(v)) for v in gains)
    return f"""    {{
        const {R} v = ref[3] * cos{F}({e}[2]) + {kx} * {e}[0];
        const {R} omega = ref[4] + ref[3] * ({ky} * {e}[1] + {kt} * sin{F}({e}[2]));
        const {R} d = s->sign * s->half_track * omega;
        {out[0]} = v + d;
        {out[1]} = v - d;
    }}"""


@dataclass
class _Parts:
    """What one kind of controller puts into the generated C: arrays and FLCs (``code``), state fields, the
    bodies of reset and step with their declarations, its error frame, and a table form's deviation."""
    controller: Controller
    name: str
    real: _c.Real
    guard: _Guard
    gains: list[float]
    form: str
    grid: object
    lines: list[str]
    code: list[str]
    state: list[str]
    used: set[str] = field(default_factory=set)
    deviation: float | None = None
    reset: str = ""
    reset_decl: str = ""
    step: str = ""
    step_decl: str = ""
    frame: str = "robot"


def _fuzzy_pid_parts(p: _Parts) -> None:
    """The six fuzzy PI+PD blocks: their FLCs (exact or tabulated), gains and input ranges."""
    controller, name, real, guard, g, form, grid = p.controller, p.name, p.real, p.guard, p.gains, p.form, p.grid
    assert isinstance(controller, FuzzyPID)  # _PARTS is looked up by the controller's class
    R, F, zero = real.type, real.fn, real.lit(0.0)
    systems: list[FIS] = []
    for s in systems_of(controller):
        refuse_type2(s, "C code generation")
        assert isinstance(s, FIS)
        systems.append(s)
    distinct: list[FIS] = []
    for s in systems:
        if not any(s == d for d in distinct):
            distinct.append(s)
    settings = FisSettings(controller.samples, controller.sampling)
    for k, fis in enumerate(distinct):
        line = f"FLC {k}" + (" (all blocks)" if len(distinct) == 1 else "") + ": " + " ".join(describe(fis, settings))
        if form == "table":
            table = Table.of(fis, settings, checked_grid(DEFAULT_GRID if grid is None else grid))
            p.code.append(table_chunk(table, f"{name}_flc{k}", real, public=False))
            p.deviation = max(p.deviation or 0.0, table.deviation)
            line += " " + table.describe()
        else:
            text, u = chunk(fis, f"{name}_flc{k}", real, settings, public=False)
            p.used |= u
            p.code.append(text)
        p.lines.append(line)
    block_fis = [next(k for k, d in enumerate(distinct) if d == systems[0 if len(systems) == 1 else b])
                 for b in range(6)]
    gains = [g[4 * b : 4 * b + 4] for b in range(6)]
    ranges = [distinct[f].inputs[0].range + distinct[f].inputs[1].range for f in block_fis]
    p.code.append(f"/* Per block {', '.join(BLOCKS)}: Ke, Kd, alpha, beta; the FLC's input ranges E lo, hi, CE lo, hi. */")
    p.code.append(f"static const {R} {name}_gain[6][4] = {{\n    " + ",\n    ".join("{" + real.array(x) + "}" for x in gains) + "\n};")
    p.code.append(f"static const {R} {name}_range[6][4] = {{\n    " + ",\n    ".join("{" + real.array(x) + "}" for x in ranges) + "\n};")
    p.code.append(f"static int (*const {name}_flc[6])(const {R} in[2], {R} out[1]) = {{"
                + ", ".join(f"{name}_flc{f}_eval" for f in block_fis) + "};")
    p.state += [f"{R} e_prev[6];   /* previous error per block */", f"{R} integral[6]; /* sum of uf dt per block */",
              f"{R} uf[6];       /* FLC output per block at the last step */",
              "int first;       /* no step since reset: CE = 0 */"] + guard.state
    p.reset = "for (b = 0; b < 6; ++b) s->e_prev[b] = s->integral[b] = s->uf[b] = ZERO;\n    s->first = 1;" + guard.reset
    p.reset_decl = "int b;\n    "
    p.step = f"""    for (b = 0; b < 6; ++b) {{
        const {R} *k = {name}_gain[b], *lim = {name}_range[b];
        const {R} eb = e[b / 2];
        const {R} de = s->first ? {zero} : (eb - s->e_prev[b]) / s->dt;
        {R} x[2];
        s->e_prev[b] = eb;
        x[0] = fmin{F}(fmax{F}(k[0] * eb, lim[0]), lim[1]);
        x[1] = fmin{F}(fmax{F}(k[1] * de, lim[2]), lim[3]);
        (void){name}_flc[b](x, &s->uf[b]);
        pending[b] = {guard.pending("s->integral[b]", "s->uf[b] * s->dt")};
        u[b] = k[2] * pending[b] + k[3] * s->uf[b];
    }}
    s->first = 0;
{guard.fuzzy_wheels(controller.feedforward)}"""
    p.step_decl = f"{R} e[3], u[6], pending[6], left = {zero}, right = {zero};\n    int b;"
    p.frame = controller.error_frame


def _pid_parts(p: _Parts) -> None:
    """The six linear PID blocks: one integral and one derivative per loop."""
    controller, name, real, guard, g = p.controller, p.name, p.real, p.guard, p.gains
    assert isinstance(controller, LoopController)  # _PARTS is looked up by the controller's class
    R, zero = real.type, real.lit(0.0)
    p.code.append(f"/* Per block {', '.join(BLOCKS)}: kp, ki, kd. */")
    p.code.append(f"static const {R} {name}_gain[6][3] = {{\n    " + ",\n    ".join("{" + real.array(g[3 * b : 3 * b + 3]) + "}" for b in range(6)) + "\n};")
    p.state += [f"{R} e_prev[3];   /* previous error per loop */", f"{R} integral[3]; /* sum of e dt per loop */",
              "int first;       /* no step since reset: derivative 0 */"] + guard.state
    p.reset = "for (j = 0; j < 3; ++j) s->e_prev[j] = s->integral[j] = ZERO;\n    s->first = 1;" + guard.reset
    p.reset_decl = "int j;\n    "
    p.step = f"""    for (j = 0; j < 3; ++j) {{
        de[j] = s->first ? {zero} : (e[j] - s->e_prev[j]) / s->dt;
        pending[j] = {guard.pending("s->integral[j]", "e[j] * s->dt")};
        s->e_prev[j] = e[j];
    }}
    s->first = 0;
{guard.pid_wheels(controller.feedforward)}"""
    p.step_decl = f"{R} e[3], de[3], pending[3], sum[2], left = {zero}, right = {zero};\n    int j, w, held[3] = {{0, 0, 0}};"
    p.frame = controller.error_frame


def _kanayama_parts(p: _Parts) -> None:
    """Kanayama's law: no state of its own."""
    real, g = p.real, p.gains
    R = real.type
    p.state.append("int unused;      /* Kanayama's controller has no state of its own */")
    p.reset, p.reset_decl = "s->unused = 0;", ""
    p.step = _kanayama_law(g, real, "e", ("left", "right"))
    p.step_decl = f"{R} e[3], left, right;"
    p.frame = "robot"


# The C of each controller class the core runs; a registered kind built on one of them (fpid_core.control.KINDS,
# its class derived from it) is written as that class is.
_PARTS: dict[type, Callable[[_Parts], None]] = {FuzzyPID: _fuzzy_pid_parts, PID: _pid_parts, Kanayama: _kanayama_parts}


def export_controller_sources(controller: Controller, name: str, precision: str = "double",
                              about: list[str] | None = None, form: str = "exact",
                              grid: object = None, robot: Robot | None = None) -> tuple[dict[str, str], float | None]:
    """``{NAME.h: text, NAME.c: text}`` for ``controller`` and, for a FuzzyPID in the table form, the largest
    measured deviation of its tables from the exact FLCs (see :func:`fpid_core.codegen.export_controller`).
    ``robot``: whose wheel limits an anti-windup holds against (compiled in); required with anti-windup."""
    form = checked_form(form)
    if form == "table" and not isinstance(controller, FuzzyPID):
        raise ValueError(f"form 'table' tabulates a FuzzyPID's FLCs; a {type(controller).__name__} has none")
    if form == "exact" and grid is not None:
        raise ValueError("grid is an option of form 'table'")
    parts = next((_PARTS[c] for c in type(controller).__mro__ if c in _PARTS), None)
    if parts is None:
        raise TypeError(f"controller must be a FuzzyPID, PID or Kanayama (or of a kind built on one), got "
                        f"{type(controller).__name__}")
    name = _c.checked_name(name)
    real = _c.Real(_c.checked_precision(precision))
    guard = _Guard.of(controller, robot, name, real)
    g = [float(v) for v in controller.gains]
    lines = [f"Tracking controller {type(controller).__name__}{_settings(controller)}: {', '.join(f'{n} = {v!r}' for n, v in zip(controller.gain_names, g))}."]
    state = [f"{real.type} dt;         /* sampling interval [s] */", f"{real.type} half_track; /* L [m] */",
             f"{real.type} sign;       /* +1: turning with vL - vR (the paper), -1: the standard sign */"]
    p = _Parts(controller, name, real, guard, g, form, grid, lines, [], state)
    parts(p)
    if about:
        lines += about
    p.code += guard.code
    body = support(p.used, real) + "\n" + "\n\n".join(p.code) + _functions(p)
    return _c.files(name, lines, real, _declarations(name, real.type, state), body), p.deviation


def _functions(p: _Parts) -> str:
    """The C of NAME_reset, NAME_init, NAME_state_size and NAME_step around the controller's own parts."""
    name, real, guard = p.name, p.real, p.guard
    R, zero, one = real.type, real.lit(0.0), real.lit(1.0)
    return f"""

void {name}_reset({name}_state *s)
{{
    {p.reset_decl}{p.reset.replace("ZERO", zero)}
}}

int {name}_init({name}_state *s, {R} dt, {R} half_track, int wheel_sign)
{{
    if (!(dt > {zero}) || !isfinite(dt)) return 1;
    if (!(half_track > {zero}) || !isfinite(half_track)) return 2;
    if (wheel_sign != 1 && wheel_sign != -1) return 3;
    s->dt = dt;
    s->half_track = half_track;
    s->sign = wheel_sign == 1 ? {one} : -{one};
    {name}_reset(s);
    return 0;
}}

unsigned long {name}_state_size(void) {{ return (unsigned long)sizeof({name}_state); }}

void {name}_step({name}_state *s, const {R} pose[3], const {R} ref[5], {R} wheels[2])
{{
    {p.step_decl}
{_errors(p.frame, R, real.fn, real)}
{guard.lateral(p.frame)}
{guard.observe()}
{guard.forgetting()}{p.step}

{guard.observed()}
    wheels[0] = left;
    wheels[1] = right;
}}
"""


def _declarations(name: str, R: str, state: list[str]) -> str:
    """The header's state struct and prototypes, each with what it takes and returns."""
    st = "\n    ".join(state)
    return f"""/* Everything the controller remembers between steps; plain data (no pointers), so it may be copied. */
typedef struct {{
    {st}
}} {name}_state;

/* Binds the sampling interval dt [s], the half track L [m] and the wheel sign (+1: the robot turns with
 * vL - vR, fpid's "left_minus_right", the paper's; -1: the standard sign) and clears the state. Returns 0, or
 * 1 / 2 / 3 when dt / half_track is not finite and > 0 / wheel_sign is not +1 or -1 (the state is then untouched). */
int {name}_init({name}_state *s, {R} dt, {R} half_track, int wheel_sign);

/* Clears the state (as after {name}_init), keeping dt, L and the wheel sign. */
void {name}_reset({name}_state *s);

/* One control update at sample k: pose = measured (x [m], y [m], theta [rad]), ref = (x_r, y_r, theta_r,
 * v_r [m/s], omega_r [rad/s]) at the same instant; writes the wheel speed commands (vL, vR) [m/s]. */
void {name}_step({name}_state *s, const {R} pose[3], const {R} ref[5], {R} wheels[2]);

/* sizeof({name}_state) in bytes, for hosts that allocate the state without this header (fpid's loader). */
unsigned long {name}_state_size(void);"""


def _settings(c: Controller) -> str:
    if isinstance(c, LoopController):
        extra = "" if c.anti_windup == "none" else f", anti-windup {c.anti_windup}"
        extra += f", lateral gain {c.lateral_gain!r} 1/m" if c.lateral_gain else ""
        if c.observer_gain:
            extra += f", disturbance observer lambda {c.observer_gain!r}" + (" with lead" if c.observer_lead else "")
        extra += f", integral leak {c.integral_leak!r} 1/s" if c.integral_leak else ""
        extra += f", integral band {c.integral_band!r} m" if c.integral_band else ""
        if c.kanayama_base is not None:
            extra += ", on Kanayama's law with " + ", ".join(f"{n} = {v!r}" for n, v in zip(KANAYAMA_GAIN_NAMES,
                                                                                         c.kanayama_base))
        return f" (error frame {c.error_frame}, feed-forward {'on' if c.feedforward else 'off'}{extra})"
    return ""


def _motor_step(real: _c.Real, command: str, motor: str, indent: str) -> str:
    # The C of fpid::motor_step: `motor` moves towards `command` by at most stp, then is clipped to +-v (both
    # declared by the caller), operation by operation so the bits are the core's.
    R, F, zero = real.type, real.fn, real.lit(0.0)
    return f"""{indent}const {R} dv = {command} - {motor};
{indent}{R} m = {command};
{indent}if (fabs{F}(dv) > stp) m = {motor} + (dv > {zero} ? stp : -stp);
{indent}if (fabs{F}(m) > v) m = m > {zero} ? v : -v;
{indent}{motor} = m;"""


class _Guard:
    """The C of a six-loop controller's wheel sums, anti-windup and lateral coupling, operation by operation
    as cpp/src/control/controllers.cpp does them (so the generated controller gives the same bits)."""

    def __init__(self, controller: Controller, limits: tuple[float, float], name: str, real: _c.Real,
                 robot: Robot | None = None) -> None:
        self.c, self.name, self.real = controller, name, real
        loop = controller if isinstance(controller, LoopController) else None
        self.mode = loop.anti_windup if loop is not None else "none"
        self.tracking_time = loop.tracking_time if loop is not None else 1.0  # read with anti-windup only
        self.k = loop.lateral_gain if loop is not None else 0.0
        self.leak = loop.integral_leak if loop is not None else 0.0
        self.band = loop.integral_band if loop is not None else 0.0
        R = real.type
        self.state = [f"{R} motor[2];    /* modelled motor speeds [m/s] (anti-windup) */"] if self.mode != "none" else []
        self.reset = "\n    s->motor[0] = s->motor[1] = ZERO;" if self.mode != "none" else ""
        self.code: list[str] = []
        self.observer = None
        if loop is not None and loop.observer_gain:
            assert robot is not None  # of() requires one with an observer
            self.observer = _Observer(loop, robot, name, real)
        if self.mode != "none" or self.observer:
            speed, accel = (real.lit(v) if v != float("inf") else ("INFINITY" if real.precision == "double" else "(float)INFINITY")
                            for v in limits)
            self.code.append(f"/* The robot's wheel limits the anti-windup holds against and the observer's motors obey: speed [m/s], acceleration [m/s^2]. */\n"
                             f"static const {R} {name}_limit[2] = {{{speed}, {accel}}};")
        if self.observer:
            self.state += self.observer.state
            self.reset += self.observer.reset
            self.code.append(self.observer.code)

    @classmethod
    def of(cls, controller: Controller, robot: Robot | None, name: str, real: _c.Real) -> _Guard:
        if isinstance(controller, LoopController) and (controller.anti_windup != "none" or controller.observer_gain):
            if robot is None:
                what = (f"anti_windup = {controller.anti_windup!r} holds against a robot's wheel limits"
                        if controller.anti_windup != "none" else
                        "disturbance observer models a robot's motors (wheel limits, actuation delay, integration)")
                raise ValueError(f"the controller's {what}: pass robot= (export_result takes the tuning robot's)")
            if not isinstance(robot, Robot):
                raise TypeError(f"robot must be a fpid_core.Robot, got {type(robot).__name__}")
        inf = float("inf")
        limits = (inf, inf) if robot is None else (
            inf if robot.wheel_speed_limit is None else float(robot.wheel_speed_limit),
            inf if robot.wheel_accel_limit is None else float(robot.wheel_accel_limit))
        return cls(controller, limits, name, real, robot)

    def lateral(self, frame: str) -> str:
        if not self.k:
            return ""
        R, F, real = self.real.type, self.real.fn, self.real
        two = real.lit(2.0)
        pi = _PI + ("" if real.precision == "double" else "f")
        e2 = "e[1]" if frame == "robot" else (f"(-sin{F}(pose[2]) * (ref[0] - pose[0]) + cos{F}(pose[2]) * (ref[1] - pose[1]))")
        return f"""    {{
        /* lateral convergence: the heading loops track theta_r + atan(k e2), e2 the robot-frame lateral error */
        const {R} r = remainder{F}(e[2] + atan{F}({real.lit(self.k)} * {e2}), {two} * {pi});
        e[2] = r <= -{pi} ? r + {two} * {pi} : r;
    }}"""

    def forgetting(self) -> str:
        """This step's ``keep`` (the integrals' leak factor) and ``hold`` (conditional integration), as the
        core's LoopOptions::integral_leak and integral_band compute them (nothing when both are off)."""
        R, real = self.real.type, self.real
        one = real.lit(1.0)
        out = ""
        if self.leak:
            out += f"""    /* integrators that forget: the integrals leak with time constant 1 / integral_leak */
    const {R} keep = {one} / ({one} + {real.lit(self.leak)} * s->dt);
"""
        if self.band:
            b = real.lit(self.band)
            out += f"""    /* conditional integration: the integrators hold while the robot is farther than {self.band!r} m from its reference point */
    int hold;
    {{
        const {R} dx = ref[0] - pose[0], dy = ref[1] - pose[1];
        hold = dx * dx + dy * dy > {b} * {b};
    }}
"""
        return out

    def pending(self, integral: str, increment: str) -> str:
        """The C of an integral advanced by ``increment`` this step, with the leak and the band."""
        advanced = f"{integral} * keep + {increment}" if self.leak else f"{integral} + {increment}"
        return f"hold ? {integral} : {advanced}" if self.band else advanced

    def _feedforward(self, ff: bool) -> str:
        if not ff:
            return ""
        R = self.real.type
        base = self.c.kanayama_base if isinstance(self.c, LoopController) else None
        if base is not None:
            return f"""    {{
        /* Kanayama's law on the robot-frame errors, fed forward: the blocks add their correction to it */
        {R} eb[3];
{_errors("robot", R, self.real.fn, self.real, "eb")}
{_kanayama_law(base, self.real, "eb", ("ff[0]", "ff[1]"))}
    }}
"""
        return f"""    {{
        /* the reference body speeds (v_r, omega_r) as wheel speeds, through the wheel sign */
        const {R} d = s->sign * s->half_track * ref[4];
        ff[0] = ref[3] + d;
        ff[1] = ref[3] - d;
    }}
"""

    def _compensate(self) -> str:
        return "\n            sum[w] -= comp[w];" if self.observer else ""

    def observe(self) -> str:
        """The observer's update from the measured pose, into comp[2] (nothing without an observer)."""
        if not self.observer:
            return ""
        R = self.real.type
        return f"""    {R} comp[2];
    {self.name}_observe(s, pose, comp);"""

    def observed(self) -> str:
        """The commands sent enter the observer's motors (nothing without an observer)."""
        if not self.observer:
            return ""
        R = self.real.type
        return f"""    {{
        const {R} sent[2] = {{left, right}};
        {self.name}_sent(s, sent);
    }}"""

    def _reach(self) -> str:
        # lo, hi: the command range the modelled motor reaches this step; dir: +1 / -1 when sum is beyond it.
        R, F = self.real.type, self.real.fn
        n = self.name
        return f"""const {R} stp = {n}_limit[1] * s->dt;
            lo = fmax{F}(-{n}_limit[0], s->motor[w] - stp);
            hi = fmin{F}({n}_limit[0], s->motor[w] + stp);
            dir = sum[w] > hi ? ONE : sum[w] < lo ? -ONE : ZERO;""".replace("ONE", self.real.lit(1.0)).replace("ZERO", self.real.lit(0.0))

    def _send(self, indent: str) -> str:
        R, F = self.real.type, self.real.fn
        n = self.name
        return f"""{indent}{{
{indent}    /* sent clipped to the speed limit; the motor model follows it as the robot's motor does (fpid::motor_step) */
{indent}    const {R} v = {n}_limit[0], stp = {n}_limit[1] * s->dt;
{indent}    const {R} sent = fmin{F}(fmax{F}(sum[w], -v), v);
{_motor_step(self.real, "sent", "s->motor[w]", indent + "    ")}
{indent}    sum[w] = sent;
{indent}}}"""

    def fuzzy_wheels(self, ff: bool) -> str:
        R = self.real.type
        zero = self.real.lit(0.0)
        tt = self.real.lit(self.tracking_time) if self.mode != "none" else ""
        n = self.name
        ffd = f", ff[2] = {{{zero}, {zero}}}" if ff else ""
        head = f"""    {{
        {R} sum[2]{ffd};
        int w, j;
{self._feedforward(ff)}        for (w = 0; w < 2; ++w) {{
            sum[w] = {zero};
            for (j = 0; j < 3; ++j) sum[w] += u[2 * j + w];
            {"sum[w] += ff[w];" if ff else ""}{self._compensate()}"""
        if self.mode == "none":
            body = """
            for (j = 0; j < 3; ++j) s->integral[2 * j + w] = pending[2 * j + w];
        }"""
        elif self.mode == "clamping":
            body = f"""
            {{
                {R} lo, hi, dir;
                {self._reach()}
                if (dir != {zero}) {{
                    sum[w] = {zero};
                    for (j = 0; j < 3; ++j) {{
                        const int b = 2 * j + w;
                        const {R} *k = {n}_gain[b];
                        if (k[2] * (pending[b] - s->integral[b]) * dir > {zero}) {{
                            sum[w] += k[2] * s->integral[b] + k[3] * s->uf[b];  /* held: it would push the wheel out */
                        }} else {{
                            s->integral[b] = pending[b];
                            sum[w] += u[b];
                        }}
                    }}
                    {"sum[w] += ff[w];" if ff else ""}{self._compensate()}
                }} else {{
                    for (j = 0; j < 3; ++j) s->integral[2 * j + w] = pending[2 * j + w];
                }}
            }}
{self._send("            ")}
        }}"""
        else:
            body = f"""
            {{
                {R} lo, hi, dir;
                int n_active = 0;
                {self._reach()}
                for (j = 0; j < 3; ++j) s->integral[2 * j + w] = pending[2 * j + w];
                for (j = 0; j < 3; ++j) n_active += {n}_gain[2 * j + w][2] != {zero};
                if (dir != {zero} && n_active > 0) {{
                    const {R} excess = fmin{self.real.fn}(fmax{self.real.fn}(sum[w], lo), hi) - sum[w];
                    if (excess != {zero}) {{
                        /* back-calculation: the integral terms move by (sat(u) - u) dt / Tt in all, shared equally */
                        const {R} du = excess * s->dt / ({tt} * ({R})n_active);
                        for (j = 0; j < 3; ++j)
                            if ({n}_gain[2 * j + w][2] != {zero}) s->integral[2 * j + w] += du / {n}_gain[2 * j + w][2];
                    }}
                }}
            }}
{self._send("            ")}
        }}"""
        return head + body + """
        left = sum[0];
        right = sum[1];
    }"""

    def pid_wheels(self, ff: bool) -> str:
        R, F = self.real.type, self.real.fn
        zero = self.real.lit(0.0)
        n = self.name
        sums = f"""        for (w = 0; w < 2; ++w) {{
            sum[w] = {zero};
            for (j = 0; j < 3; ++j) {{
                const {R} *k = {n}_gain[2 * j + w];
                sum[w] += k[0] * e[j] + k[1] * (held[j] ? s->integral[j] : pending[j]) + k[2] * de[j];
            }}
            {"sum[w] += ff[w];" if ff else ""}{self._compensate()}
        }}"""
        head = f"""    {{
        {f"{R} ff[2] = {{{zero}, {zero}}};" if ff else ""}
{self._feedforward(ff)}{sums}"""
        if self.mode == "none":
            return head + """
        for (j = 0; j < 3; ++j) s->integral[j] = pending[j];
        left = sum[0];
        right = sum[1];
    }"""
        tt = self.real.lit(self.tracking_time)
        hold = ""
        if self.mode == "clamping":
            hold = f"""
        if (dirs[0] != {zero} || dirs[1] != {zero}) {{
            /* one integral per loop feeds both wheels: it holds when its increment pushes either saturated wheel out */
            for (j = 0; j < 3; ++j)
                for (w = 0; w < 2; ++w) held[j] = held[j] || {n}_gain[2 * j + w][1] * e[j] * dirs[w] > {zero};
{sums.replace(chr(10) + "        ", chr(10) + "            ").replace("        for (w", "            for (w", 1)}
        }}"""
        back = ""
        if self.mode == "back_calculation":
            back = f"""
        for (w = 0; w < 2; ++w) {{
            int n_active = 0;
            if (dirs[w] == {zero}) continue;
            for (j = 0; j < 3; ++j) n_active += {n}_gain[2 * j + w][1] != {zero};
            if (n_active > 0) {{
                const {R} excess = fmin{F}(fmax{F}(sum[w], los[w]), his[w]) - sum[w];
                if (excess != {zero}) {{
                    const {R} du = excess * s->dt / ({tt} * ({R})n_active);
                    for (j = 0; j < 3; ++j)
                        if ({n}_gain[2 * j + w][1] != {zero}) s->integral[j] += du / {n}_gain[2 * j + w][1];
                }}
            }}
        }}"""
        return head + f"""
        {{
            {R} los[2], his[2], dirs[2];
            for (w = 0; w < 2; ++w) {{
                {R} lo, hi, dir;
                {self._reach()}
                los[w] = lo;
                his[w] = hi;
                dirs[w] = dir;
            }}{hold}
            for (j = 0; j < 3; ++j)
                if (!held[j]) s->integral[j] = pending[j];{back}
        }}
        for (w = 0; w < 2; ++w)
{self._send("        ")}
        left = sum[0];
        right = sum[1];
    }}"""


class _Observer:
    """The C of LoopOptions' disturbance observer (cpp/src/control/controllers.cpp, detail::WheelObserver),
    operation by operation: its motors run the commands sent through the robot's delay and wheel limits
    (compiled in), and the measured change of pose is inverted under the robot's integration reading."""

    def __init__(self, controller: LoopController, robot: Robot, name: str, real: _c.Real) -> None:
        R, F = real.type, real.fn
        zero, half, one, two = real.lit(0.0), real.lit(0.5), real.lit(1.0), real.lit(2.0)
        pi = _PI + ("" if real.precision == "double" else "f")
        delay = int(robot.delay_steps)
        lam = real.lit(float(controller.observer_gain))
        self.state = [f"{R} obs_last[3];  /* the pose measured at the last step */",
                      "int obs_seen;     /* a pose has been measured since reset */",
                      f"{R} obs_motor[2]; /* the observer's modelled motor speeds over the step under way [m/s] */",
                      f"{R} obs_est[2];   /* the disturbance estimate per wheel [m/s] */",
                      f"{R} obs_prev[2];  /* the estimate one step before */"]
        self.reset = ("\n    s->obs_seen = 0;\n    s->obs_motor[0] = s->obs_motor[1] = s->obs_est[0] = s->obs_est[1] = ZERO;"
                      "\n    s->obs_prev[0] = s->obs_prev[1] = ZERO;")
        line = ""
        if delay:
            self.state += [f"{R} obs_line[{2 * delay}]; /* commands not yet applied ({delay} samples), a ring */",
                           "int obs_head;"]
            self.reset += f"\n    {{\n        int i;\n        for (i = 0; i < {2 * delay}; ++i) s->obs_line[i] = ZERO;\n    }}\n    s->obs_head = 0;"
            line = f"""
    for (w = 0; w < 2; ++w) {{
        const {R} oldest = s->obs_line[s->obs_head + w];
        s->obs_line[s->obs_head + w] = applied[w];
        applied[w] = oldest;
    }}
    s->obs_head = (s->obs_head + 2) % {2 * delay};"""
        shape = (f"cos{F}(h)" if robot.integration != "exact" else f"h == {zero} ? {one} : sin{F}(h) / h")
        give = f"{two} * s->obs_est[w] - s->obs_prev[w]" if controller.observer_lead else "s->obs_est[w]"
        self.code = f"""/* The disturbance observer: the wheel speeds that moved the robot over the last step, from the measured
 * poses, less what its motors applied; lambda = {controller.observer_gain!r}. */
static void {name}_observe({name}_state *s, const {R} pose[3], {R} comp[2])
{{
    int w;
    if (s->obs_seen) {{
        const {R} r = remainder{F}(pose[2] - s->obs_last[2], {two} * {pi});
        const {R} turn = r <= -{pi} ? r + {two} * {pi} : r;
        const {R} h = {half} * turn, mid = s->obs_last[2] + h;
        const {R} chord = (pose[0] - s->obs_last[0]) * cos{F}(mid) + (pose[1] - s->obs_last[1]) * sin{F}(mid);
        const {R} shape = {shape};
        const {R} v = chord / (s->dt * shape), d = s->sign * s->half_track * (turn / s->dt);
        const {R} seen[2] = {{v + d, v - d}};
        for (w = 0; w < 2; ++w) {{
            s->obs_prev[w] = s->obs_est[w];
            s->obs_est[w] += {lam} * ((seen[w] - s->obs_motor[w]) - s->obs_est[w]);
        }}
    }}
    for (w = 0; w < 3; ++w) s->obs_last[w] = pose[w];
    s->obs_seen = 1;
    for (w = 0; w < 2; ++w) comp[w] = {give};
}}

/* The commands sent [m/s] pass the robot's delay and motors (fpid::motor_step) in the observer's model. */
static void {name}_sent({name}_state *s, const {R} sent[2])
{{
    const {R} v = {name}_limit[0], stp = {name}_limit[1] * s->dt;
    {R} applied[2];
    int w;
    applied[0] = sent[0];
    applied[1] = sent[1];{line}
    for (w = 0; w < 2; ++w) {{
{_motor_step(real, "applied[w]", "s->obs_motor[w]", "        ")}
    }}
}}"""
