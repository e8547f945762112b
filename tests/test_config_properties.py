"""Property tests of the configuration loader: random TOML documents built from the known sections and keys
with values of any TOML type (numbers of any size, NaN, inf, strings, booleans, dates, arrays, tables) are either
used or refused with ``ConfigError``; no other exception escapes ``loads`` or the builders."""

from __future__ import annotations

import datetime
import json
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fpid_core.cli.config import ConfigError, loads

SETTINGS = settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])

KEYS = {
    None: ["seed", "threads"],
    "reference": ["path", "start", "duration", "dt", "heading", "initial_pose", "radius", "speed", "center",
                  "start_angle", "clockwise", "name", "ax", "ay", "fx", "fy", "phase", "points", "bc", "file"],
    "robot": ["dt", "half_track", "wheel_radius", "wheel_sign", "integration", "wheel_speed_limit", "delay_steps",
              "slip", "radius_scale", "half_track_scale", "pose_noise_std", "noise_seed"],
    "disturbance": ["type"],
    "controller": ["kind", "gains", "gains_from", "error_frame", "feedforward", "fis", "samples", "sampling"],
    "cost": ["window", "weights"],
    "optimizer": ["name", "n"],
}
UNKNOWN = ["bogus", "spead", "mass", "amplitude", "x"]
NAMES = ["infinity", "star", "circle", "line", "lissajous", "waypoints", "samples", "nominal", "wheel_sine", "robust", "none",
         "fuzzy_pid", "pid", "kanayama", "robot", "world", "standard", "euler", "linspace", "natural", "clamped",
         "", "no/such/file.csv", "no/such.fis", "no/such.json", "\u00e9\u00e8", "nan", "inf"]
# Cheap reals only where the product with another key sets the sample count: a path is built for real, so a
# finite (duration / dt) must stay small; the extremes make the count overflow or the size check refuse.
REALS = [0.0, -0.0, 1.0, -1.0, 0.1, 0.5, 2.0, 4.0, 10.0, 1e-300, 5e-324, 1e308, -1e308, math.inf, -math.inf,
         math.nan, 0.7, 3.0]
INTS = [0, 1, 2, -1, 3, 6, 24, 101, 2**31, 2**63 - 1, -(2**63)]


def toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)  # a JSON string is a TOML basic string
    if isinstance(v, (datetime.datetime, datetime.date, datetime.time)):
        return v.isoformat()
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{json.dumps(k)} = {toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(v)


scalars = st.one_of(
    st.sampled_from(REALS),
    st.sampled_from(INTS),
    st.booleans(),
    st.sampled_from(NAMES),
    st.text(max_size=8),
    st.just(datetime.datetime(1979, 5, 27, 7, 32)),
    st.just(datetime.date(2024, 1, 1)),
    st.just(datetime.time(7, 32)),
)
values = st.recursive(
    scalars,
    lambda inner: st.one_of(st.lists(inner, max_size=30), st.dictionaries(st.sampled_from(["x", "type"]), inner, max_size=2)),
    max_leaves=40,
)
# Poses and gains are number lists of a given length far more often than random values would be.
number_lists = st.one_of(
    st.lists(st.sampled_from(REALS), min_size=3, max_size=3),
    st.lists(st.sampled_from(REALS + INTS), min_size=18, max_size=24),
    st.lists(st.lists(st.sampled_from(REALS), min_size=2, max_size=2), min_size=0, max_size=5),
)
any_value = st.one_of(values, number_lists)


def plausible(key: str) -> st.SearchStrategy:
    """Values of the type the key takes, so that most documents get past the first check."""
    if key in ("seed", "threads", "samples", "delay_steps", "noise_seed", "n"):
        return st.sampled_from(INTS)
    if key in ("path", "type", "kind", "name", "wheel_sign", "integration", "error_frame", "sampling", "bc", "window",
               "file", "fis", "gains_from"):
        return st.sampled_from(NAMES)
    if key in ("start", "initial_pose", "center", "points", "gains", "weights", "slip"):
        return st.one_of(number_lists, st.sampled_from(["nominal", "robust"]))
    if key in ("clockwise", "feedforward"):
        return st.booleans()
    return st.sampled_from(REALS)


def entry(draw: st.DrawFn, key: str) -> str:
    value = draw(plausible(key) if draw(st.integers(0, 3)) else any_value)
    return f"{key} = {toml_value(value)}"


@st.composite
def documents(draw: st.DrawFn) -> str:
    lines = [entry(draw, k) for k in draw(st.lists(st.sampled_from(KEYS[None]), unique=True, max_size=2))]
    for section in draw(st.lists(st.sampled_from([k for k in KEYS if k]), unique=True, max_size=5)):
        lines.append(f"[{section}]")
        keys = draw(st.lists(st.sampled_from(KEYS[section]), unique=True, max_size=6))
        if not draw(st.integers(0, 9)):
            keys.append(draw(st.sampled_from(UNKNOWN)))
        lines += [entry(draw, k) for k in keys]
    for _ in range(draw(st.integers(0, 2))):
        lines.append("[[scenario]]")
        lines += [entry(draw, k) for k in draw(st.lists(st.sampled_from(["start", "disturbance", "weight"]),
                                                       unique=True))]
    return "\n".join(lines) + "\n"


def exercise(text: str) -> int:
    """Every builder ``fpid tune`` / ``fpid simulate`` calls, each on its own; only ConfigError may escape.

    Returns how many builders accepted the document.
    """
    try:
        cfg = loads(text)
    except ConfigError as exc:
        assert str(exc).startswith("<config>: ")
        return 0
    ref = None
    accepted = 0

    def attempt(fn, *args):
        nonlocal accepted
        try:
            out = fn(*args)
        except ConfigError as exc:
            assert str(exc).startswith("<config>: ")
            return None
        accepted += 1
        return out

    attempt(lambda: cfg.seed)
    attempt(lambda: cfg.threads)
    ref = attempt(cfg.reference)
    if ref is not None:
        assert np.all(np.isfinite(ref.as_array()))
    attempt(cfg.robot, ref)
    attempt(cfg.disturbance)
    attempt(cfg.controller_kind)
    attempt(cfg.controller_options)
    attempt(cfg.controller)
    attempt(cfg.controller, [1.0] * 24)
    for k, sc in enumerate(cfg.data.get("scenario", [])):
        if isinstance(sc, dict):
            attempt(cfg.pose, f"scenario[{k}]", "start", sc.get("start", "nominal"), cfg.section("reference").get("path"))
            attempt(cfg.disturbance, f"scenario[{k}]", sc.get("disturbance", "none"))
    return accepted


@SETTINGS
@given(documents())
def test_random_documents_raise_only_config_error(text):
    exercise(text)


@SETTINGS
@given(st.text(alphabet="[]=\"'.,#{}\n abc01eEinfa-+_:", max_size=80))
def test_random_text_raises_only_config_error(text):
    exercise(text)


@pytest.mark.parametrize(
    "text",
    [
        "[reference]\nduration = 1e308\n",  # int(duration / dt) raised OverflowError
        "[reference]\npath = []\n",  # unhashable path name: TypeError
        "[controller]\nkind = {x = 1}\n",
        "[disturbance]\ntype = []\n",
        "[controller]\nfis = 3\n",
        "[controller]\ngains_from = [1]\n",
    ],
)
def test_found_bad_values_are_config_errors(text):
    # Regressions found by the generator above, each in the builder that failed.
    cfg = loads(text)
    build = {"reference": cfg.reference, "disturbance": cfg.disturbance}.get(text[1:text.index("]")], cfg.controller)
    with pytest.raises(ConfigError, match=r"^<config>: \["):
        build()


def test_gains_as_a_string_are_refused():
    # "123" used to read as the gains [1, 2, 3] (a string iterates as its characters).
    with pytest.raises(ConfigError, match=r"\[controller\] gains: must be a list of numbers"):
        loads('[controller]\nkind = "kanayama"\ngains = "123"\n').controller()
