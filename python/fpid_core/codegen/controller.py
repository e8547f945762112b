"""A tracking controller as C: a state struct, ``NAME_init``, ``NAME_reset`` and ``NAME_step``, as the core steps it.

The step follows cpp/src/control/controllers.cpp operation by operation: the tracking errors (robot or global
frame, heading error wrapped to (-pi, pi] with remainder), then per block of a FuzzyPID
``E = clip(Ke e)``, ``CE = clip(Kd (e - e_prev) / dt)`` (0 at the first step), ``uf = FLC(E, CE)``,
``u = alpha sum(uf dt) + beta uf``, the L blocks summed into vL and the R blocks into vR in block order, and the
feed-forward of the reference speeds through the wheel sign.
"""

from __future__ import annotations

from ..control import FuzzyPID, Kanayama, PID
from ..control.base import BLOCKS, Controller
from ..fuzzy import FIS
from . import _c
from .fis import FisSettings, chunk, describe, support
from .table import DEFAULT_GRID, Table, checked_form, checked_grid, table_chunk

# pi as the core spells it (cpp/src/plant/robot.cpp); a double literal rounds it to the same number.
_PI = "3.14159265358979323846"


def _errors(frame: str, R: str, F: str, real: _c.Real) -> str:
    two = real.lit(2.0)
    pi = _PI + ("" if real.precision == "double" else "f")
    wrap = f"""    {{
        /* wrap(theta_r - theta) to (-pi, pi]: remainder is exact and lands in [-pi, pi] */
        const {R} r = remainder{F}(ref[2] - pose[2], {two} * {pi});
        e[2] = r <= -{pi} ? r + {two} * {pi} : r;
    }}"""
    if frame == "global":
        return f"""    e[0] = ref[0] - pose[0];
    e[1] = ref[1] - pose[1];
{wrap}"""
    return f"""    {{
        const {R} dx = ref[0] - pose[0], dy = ref[1] - pose[1];
        const {R} c = cos{F}(pose[2]), sn = sin{F}(pose[2]);
        e[0] = c * dx + sn * dy;
        e[1] = -sn * dx + c * dy;
    }}
{wrap}"""


def _feedforward(real: _c.Real) -> str:
    return """    {
        /* the reference body speeds (v_r, omega_r) as wheel speeds, through the wheel sign */
        const REAL d = s->sign * s->half_track * ref[4];
        left += ref[3] + d;
        right += ref[3] - d;
    }""".replace("REAL", real.type)


def export_controller_sources(controller: Controller, name: str, precision: str = "double",
                              about: list[str] | None = None, form: str = "exact",
                              grid: object = None) -> tuple[dict[str, str], float | None]:
    """``{NAME.h: text, NAME.c: text}`` for ``controller`` and, for a FuzzyPID in the table form, the largest
    measured deviation of its tables from the exact FLCs (see :func:`fpid_core.codegen.export_controller`)."""
    form = checked_form(form)
    if form == "table" and not isinstance(controller, FuzzyPID):
        raise ValueError(f"form 'table' tabulates a FuzzyPID's FLCs; a {type(controller).__name__} has none")
    if form == "exact" and grid is not None:
        raise ValueError("grid is an option of form 'table'")
    deviation = None
    if not isinstance(controller, (FuzzyPID, PID, Kanayama)):
        raise TypeError(f"controller must be a FuzzyPID, PID or Kanayama, got {type(controller).__name__}")
    name = _c.checked_name(name)
    real = _c.Real(_c.checked_precision(precision))
    R, F = real.type, real.fn
    zero, one = real.lit(0.0), real.lit(1.0)
    g = [float(v) for v in controller.gains]
    lines = [f"Tracking controller {type(controller).__name__}{_settings(controller)}: {', '.join(f'{n} = {v!r}' for n, v in zip(controller.gain_names, g))}."]
    used: set[str] = set()
    code: list[str] = []
    state = [f"{R} dt;         /* sampling interval [s] */", f"{R} half_track; /* L [m] */",
             f"{R} sign;       /* +1: turning with vL - vR (the paper), -1: the standard sign */"]
    if isinstance(controller, FuzzyPID):
        systems = controller._fis
        distinct: list[FIS] = []
        for s in systems:
            if not any(s == d for d in distinct):
                distinct.append(s)
        settings = FisSettings(controller.samples, controller.sampling)
        for k, fis in enumerate(distinct):
            line = f"FLC {k}" + (" (all blocks)" if len(distinct) == 1 else "") + ": " + " ".join(describe(fis, settings))
            if form == "table":
                table = Table.of(fis, settings, checked_grid(DEFAULT_GRID if grid is None else grid))
                code.append(table_chunk(table, f"{name}_flc{k}", real, public=False))
                deviation = max(deviation or 0.0, table.deviation)
                line += " " + table.describe()
            else:
                text, u = chunk(fis, f"{name}_flc{k}", real, settings, public=False)
                used |= u
                code.append(text)
            lines.append(line)
        block_fis = [next(k for k, d in enumerate(distinct) if d == systems[0 if len(systems) == 1 else b])
                     for b in range(6)]
        gains = [g[4 * b : 4 * b + 4] for b in range(6)]
        ranges = [distinct[f].inputs[0].range + distinct[f].inputs[1].range for f in block_fis]
        code.append(f"/* Per block {', '.join(BLOCKS)}: Ke, Kd, alpha, beta; the FLC's input ranges E lo, hi, CE lo, hi. */")
        code.append(f"static const {R} {name}_gain[6][4] = {{\n    " + ",\n    ".join("{" + real.array(x) + "}" for x in gains) + "\n};")
        code.append(f"static const {R} {name}_range[6][4] = {{\n    " + ",\n    ".join("{" + real.array(x) + "}" for x in ranges) + "\n};")
        code.append(f"static int (*const {name}_flc[6])(const {R} in[2], {R} out[1]) = {{"
                    + ", ".join(f"{name}_flc{f}_eval" for f in block_fis) + "};")
        state += [f"{R} e_prev[6];   /* previous error per block */", f"{R} integral[6]; /* sum of uf dt per block */",
                  f"{R} uf[6];       /* FLC output per block at the last step */",
                  "int first;       /* no step since reset: CE = 0 */"]
        reset = "for (b = 0; b < 6; ++b) s->e_prev[b] = s->integral[b] = s->uf[b] = ZERO;\n    s->first = 1;"
        reset_decl = "int b;\n    "
        step = f"""    for (b = 0; b < 6; ++b) {{
        const {R} *k = {name}_gain[b], *lim = {name}_range[b];
        const {R} eb = e[b / 2];
        const {R} de = s->first ? {zero} : (eb - s->e_prev[b]) / s->dt;
        {R} x[2], u;
        s->e_prev[b] = eb;
        x[0] = fmin{F}(fmax{F}(k[0] * eb, lim[0]), lim[1]);
        x[1] = fmin{F}(fmax{F}(k[1] * de, lim[2]), lim[3]);
        (void){name}_flc[b](x, &s->uf[b]);
        s->integral[b] += s->uf[b] * s->dt;
        u = k[2] * s->integral[b] + k[3] * s->uf[b];
        if (b % 2 == 0) left += u;
        else right += u;
    }}
    s->first = 0;"""
        step_decl = f"{R} e[3], left = {zero}, right = {zero};\n    int b;"
        frame, ff = controller.error_frame, controller.feedforward
    elif isinstance(controller, PID):
        code.append(f"/* Per block {', '.join(BLOCKS)}: kp, ki, kd. */")
        code.append(f"static const {R} {name}_gain[6][3] = {{\n    " + ",\n    ".join("{" + real.array(g[3 * b : 3 * b + 3]) + "}" for b in range(6)) + "\n};")
        state += [f"{R} e_prev[3];   /* previous error per loop */", f"{R} integral[3]; /* sum of e dt per loop */",
                  "int first;       /* no step since reset: derivative 0 */"]
        reset = "for (j = 0; j < 3; ++j) s->e_prev[j] = s->integral[j] = ZERO;\n    s->first = 1;"
        reset_decl = "int j;\n    "
        step = f"""    for (j = 0; j < 3; ++j) {{
        const {R} *kl = {name}_gain[2 * j], *kr = {name}_gain[2 * j + 1];
        const {R} de = s->first ? {zero} : (e[j] - s->e_prev[j]) / s->dt;
        s->integral[j] += e[j] * s->dt;
        s->e_prev[j] = e[j];
        left += kl[0] * e[j] + kl[1] * s->integral[j] + kl[2] * de;
        right += kr[0] * e[j] + kr[1] * s->integral[j] + kr[2] * de;
    }}
    s->first = 0;"""
        step_decl = f"{R} e[3], left = {zero}, right = {zero};\n    int j;"
        frame, ff = controller.error_frame, controller.feedforward
    else:
        kx, ky, kt = (real.lit(v) for v in g)
        state.append("int unused;      /* Kanayama's controller has no state of its own */")
        reset, reset_decl = "s->unused = 0;", ""
        step = f"""    {{
        const {R} v = ref[3] * cos{F}(e[2]) + {kx} * e[0];
        const {R} omega = ref[4] + ref[3] * ({ky} * e[1] + {kt} * sin{F}(e[2]));
        const {R} d = s->sign * s->half_track * omega;
        left = v + d;
        right = v - d;
    }}"""
        step_decl = f"{R} e[3], left, right;"
        frame, ff = "robot", False
    if about:
        lines += about
    reset = reset.replace("ZERO", zero)
    body = support(used, real) + "\n" + "\n\n".join(code) + f"""

void {name}_reset({name}_state *s)
{{
    {reset_decl}{reset}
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
    {step_decl}
{_errors(frame, R, F, real)}
{step}
{_feedforward(real) if ff else ""}
    wheels[0] = left;
    wheels[1] = right;
}}
"""
    st = "\n    ".join(state)
    decls = f"""/* Everything the controller remembers between steps; plain data (no pointers), so it may be copied. */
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
    return _c.files(name, lines, real, decls, body), deviation


def _settings(c: Controller) -> str:
    if isinstance(c, (FuzzyPID, PID)):
        return f" (error frame {c.error_frame}, feed-forward {'on' if c.feedforward else 'off'})"
    return ""
