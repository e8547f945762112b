"""The TOML configuration: every error names the file, section and key; values reach the API unchanged."""

import math

import numpy as np
import pytest

import fpid_core
from fpid_core import config
from fpid_core.cli import default_config_text


def test_default_config_builds_the_paper_infinity_case():
    cfg = config.loads(default_config_text(), "<default>")
    ref = cfg.reference()
    assert len(ref) == 1001 and ref.dt == pytest.approx(0.1)
    np.testing.assert_array_equal(ref.initial_pose, fpid_core.trajectories.PAPER_START["infinity"])
    robot = cfg.robot(ref)
    assert robot == fpid_core.Robot(dt=0.1, half_track=0.1, wheel_radius=0.1, wheel_sign="paper")
    assert cfg.disturbance() is None
    assert cfg.controller_kind() == "fuzzy_pid"
    assert cfg.seed == 0 and cfg.threads is None


def test_controller_gains_reach_the_controller():
    gains = np.linspace(-1, 1, 24)
    cfg = config.loads(f"[controller]\ntype = 'fuzzy_pid'\nfeedforward = true\ngains = {gains.tolist()}\n")
    c = cfg.controller()
    assert isinstance(c, fpid_core.FuzzyPID) and c.feedforward
    np.testing.assert_array_equal(np.ravel(c.gains), gains)
    k = config.loads("[controller]\ntype = 'kanayama'\ngains = [1, 2, 3]\n").controller()
    assert isinstance(k, fpid_core.Kanayama)


def test_robust_start_and_disturbance():
    cfg = config.loads("[reference]\npath = 'star'\nstart = 'robust'\n[disturbance]\ntype = 'paper'\n")
    np.testing.assert_allclose(cfg.reference().initial_pose, (0.2, 0.1, -4.1243))
    assert cfg.disturbance() == "paper"
    cfg = config.loads("[reference]\npath = 'infinity'\nstart = [0.69, -0.02, 1.5707963267948966]\n")
    assert cfg.reference().initial_pose[2] == pytest.approx(math.pi / 2)


def test_samples_file_relative_to_the_config(tmp_path):
    t = np.arange(0, 20.01, 0.1)
    rows = "\n".join(f"{a},{np.cos(a / 5)},{np.sin(a / 5)}" for a in t)
    (tmp_path / "path.csv").write_text("t,x,y\n" + rows + "\n")
    (tmp_path / "c.toml").write_text("[reference]\npath = 'samples'\nfile = 'path.csv'\n")
    ref = config.load(tmp_path / "c.toml").reference()
    assert len(ref) == len(t)
    np.testing.assert_allclose(ref.v[5:-5], 0.2, rtol=1e-3)  # a circle of radius 1 at 1/5 rad/s


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("[robot]\nhalf_trak = 0.1\n", r"x.toml: \[robot\] half_trak: unknown key \(did you mean 'half_track'\?\)"),
        ("[robots]\n", r"x.toml: robots: unknown section"),
        ("[robot]\nhalf_track = 'wide'\n", r'\[robot\] half_track must be a number, got "wide"'),
        ("[robot]\nhalf_track = -1.0\n", r"\[robot\] half_track must be finite and > 0"),
        ("[reference]\npath = 'heart'\n", r'\[reference\] path: unknown path "heart"'),
        ("[reference]\npath = 'star'\nspeed = 2\n", r'\[reference\] speed: unknown key for path = "star"'),
        ("[reference]\nstart = [1, 2]\n", r"\[reference\] start: must be three finite numbers"),
        ("[reference]\npath = 'circle'\nradius = 1\nspeed = 1\nstart = 'robust'\n", r'preset "robust" exists for path = "infinity" or "star" only'),
        ("[controller]\ntype = 'lqr'\n", r'\[controller\] type: unknown controller "lqr"'),
        ("[controller]\ngains = [1, 2]\n", r'\[controller\] gains: type = "fuzzy_pid" takes 24 gains \(Ke_x_L, Kd_x_L, ..., beta_theta_R\), got 2'),
        ("[controller]\ngains = ['a']\n", r"\[controller\] gains: must be a list of numbers"),
        ("[disturbance]\ntype = 'wind'\n", r'\[disturbance\] type: must be one of "none", "paper", got "wind"'),
        ("seed = -1\n", r"seed: must be a non-negative integer"),
        ("[robot\n", r"x.toml: .*line 1"),
    ],
)
def test_errors_name_file_section_and_key(text, message):
    with pytest.raises(config.ConfigError, match=message):
        cfg = config.loads(text, "x.toml")
        cfg.seed
        ref = cfg.reference()
        cfg.robot(ref)
        cfg.disturbance()
        cfg.controller()


def test_missing_file_is_a_config_error(tmp_path):
    with pytest.raises(config.ConfigError, match="cannot read"):
        config.load(tmp_path / "nope.toml")
