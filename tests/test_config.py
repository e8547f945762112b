"""The TOML configuration: every error names the file, section and key; values reach the API unchanged."""

import math
import json
import re

import numpy as np
import pytest

import fpid_core
from fpid_core.cli import config
from fpid_core.cli import default_config_text


def test_default_config_builds_the_paper_infinity_case():
    cfg = config.loads(default_config_text(), "<default>")
    ref = cfg.reference()
    assert len(ref) == 1001 and ref.dt == pytest.approx(0.1)
    np.testing.assert_array_equal(ref.initial_pose, fpid_core.trajectories.NOMINAL_START["infinity"])
    robot = cfg.robot(ref)
    assert robot == fpid_core.Robot(dt=0.1, half_track=0.1, wheel_radius=0.1, wheel_sign="left_minus_right")
    assert cfg.disturbance() is None
    assert cfg.controller_kind() == "fuzzy_pid"
    assert cfg.seed == 0 and cfg.threads is None


def test_controller_gains_reach_the_controller():
    gains = np.linspace(-1, 1, 24)
    cfg = config.loads(f"[controller]\nkind = 'fuzzy_pid'\nfeedforward = true\ngains = {gains.tolist()}\n")
    c = cfg.controller()
    assert isinstance(c, fpid_core.FuzzyPID) and c.feedforward
    np.testing.assert_array_equal(np.ravel(c.gains), gains)
    k = config.loads("[controller]\nkind = 'kanayama'\ngains = [1, 2, 3]\n").controller()
    assert isinstance(k, fpid_core.Kanayama)


def test_robust_start_and_disturbance():
    cfg = config.loads("[reference]\npath = 'star'\nstart = 'robust'\n[disturbance]\ntype = 'wheel_sine'\n")
    np.testing.assert_allclose(cfg.reference().initial_pose, (0.2, 0.1, -4.1243))
    assert cfg.disturbance() == "wheel_sine"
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
        ("[controller]\nkind = 'lqr'\n", r'\[controller\] kind: unknown controller "lqr"'),
        ("[controller]\ngains = [1, 2]\n", r'\[controller\] gains: kind = "fuzzy_pid" takes 24 gains \(Ke_x_L, Kd_x_L, ..., beta_theta_R\), got 2'),
        ("[controller]\ngains = ['a']\n", r"\[controller\] gains: must be a list of numbers"),
        ("[disturbance]\ntype = 'wind'\n", r'\[disturbance\] type: must be one of "none", "wheel_sine", got "wind"'),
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


# -- gains_from: every file fpid writes with gains --------------------------------------------------------------

def _tuned(tmp_path, controller="fuzzy_pid", **options):
    res = fpid_core.tune(fpid_core.trajectories.circle(1.0, 0.5, duration=3.0), controller, n=2, generations=1, compare_baseline=False,
                         progress=False, **options)
    return res, res.save(tmp_path / "result.json")


@pytest.mark.parametrize("controller", ["fuzzy_pid", "pid", "kanayama"])
def test_gains_from_a_saved_tuning_result(tmp_path, controller):
    res, file = _tuned(tmp_path, controller)
    (tmp_path / "c.toml").write_text(f"[controller]\nkind = '{controller}'\ngains_from = 'result.json'\n")
    c = config.load(tmp_path / "c.toml").controller()
    np.testing.assert_array_equal(np.ravel(c.gains), res.x)


def test_gains_from_a_result_of_another_structure_says_what_to_set(tmp_path):
    _tuned(tmp_path, "fuzzy_pid", feedforward=True)
    # A key the file leaves out takes the tuned value; one it states otherwise is refused.
    (tmp_path / "c.toml").write_text("[controller]\ngains_from = 'result.json'\n")
    assert config.load(tmp_path / "c.toml").controller().feedforward is True
    (tmp_path / "c.toml").write_text("[controller]\nfeedforward = false\ngains_from = 'result.json'\n")
    with pytest.raises(config.ConfigError, match=r"\[controller\] feedforward: .* tuned with another feedforward: "
                       "set feedforward = true"):
        config.load(tmp_path / "c.toml").controller()
    (tmp_path / "c.toml").write_text("[controller]\nkind = 'pid'\ngains_from = 'result.json'\n")
    with pytest.raises(config.ConfigError, match=r'\[controller\] kind: .* holds gains of a "fuzzy_pid" controller: '
                       'set kind = "fuzzy_pid"'):
        config.load(tmp_path / "c.toml").controller()
    (tmp_path / "c.toml").write_text("[controller]\nfeedforward = true\ngains_from = 'result.json'\ngains_path = 'x'\n")
    with pytest.raises(config.ConfigError, match=r"gains_path: .* a tuning result with one set of gains"):
        config.load(tmp_path / "c.toml").controller()


def _reproduce_results(tmp_path):
    from fpid_core import report

    m = {"mse_x": 1.0, "mse_y": 1.0, "mse_theta": 1.0}
    cases = {"infinity": {c: {"after_first_update": m, "all_samples": m} for c in ("fuzzy_pid", "fuzzy_pid_ff", "kanayama")}}
    gains = {path: {"fuzzy_pid": [0.5] * 24, "fuzzy_pid_ff": [0.25] * 24, "kanayama": [1.0, 2.0, 3.0]}
             for path in ("infinity", "star")}
    gains["star"]["kanayama"] = [4.0, 5.0, 6.0]
    report.write_results(report.make_results(cases, metadata={"gains": gains}), tmp_path / "res", markdown=False)


def _protocol_results(tmp_path):
    """A results.json of the held-out protocol (fpid reproduce's default), reduced to what gains_from reads."""
    from fpid_core.paper import protocol

    def rec(controller, gains):
        return {"controller": controller, "training": "nominal", "gains": gains}

    runs = {"100": {"limited": {
        "infinity": {"fuzzy_pid_ff/nominal": rec("fuzzy_pid_ff", [0.25] * 24), "kanayama/nominal": rec("kanayama", [1.0, 2.0, 3.0])},
        "star": {"fuzzy_pid_ff/nominal": rec("fuzzy_pid_ff", [0.75] * 24), "kanayama/nominal": rec("kanayama", [4.0, 5.0, 6.0])},
    }}}
    (tmp_path / "fpid-results").mkdir()
    (tmp_path / "fpid-results" / "results.json").write_text(json.dumps(
        {"schema": protocol.SCHEMA, "protocol": {"robot": [{"name": "limited"}]}, "runs": runs}))


@pytest.mark.parametrize(
    ("keys", "expect"),
    [
        ("kind = 'kanayama'\ngains_path = 'star'\ngains_controller = 'kanayama/nominal'", [4.0, 5.0, 6.0]),
        ("feedforward = true\ngains_path = 'star'\ngains_controller = 'fuzzy_pid_ff/nominal'", [0.75] * 24),
    ],
)
def test_gains_from_the_protocol_results_of_fpid_reproduce(tmp_path, keys, expect):
    _protocol_results(tmp_path)
    (tmp_path / "c.toml").write_text(f"[controller]\ngains_from = 'fpid-results/results.json'\n{keys}\n")
    assert list(np.ravel(config.load(tmp_path / "c.toml").controller().gains)) == expect


@pytest.mark.parametrize(
    ("keys", "expect"),
    [
        ("kind = 'kanayama'\ngains_path = 'star'\ngains_controller = 'kanayama'", [4.0, 5.0, 6.0]),
        ("gains_path = 'infinity'\ngains_controller = 'fuzzy_pid'", [0.5] * 24),
        ("feedforward = true\ngains_path = 'infinity'\ngains_controller = 'fuzzy_pid_ff'", [0.25] * 24),
    ],
)
def test_gains_from_the_results_of_fpid_reproduce(tmp_path, keys, expect):
    _reproduce_results(tmp_path)
    (tmp_path / "c.toml").write_text(f"[controller]\ngains_from = 'res/results.json'\n{keys}\n")
    c = config.load(tmp_path / "c.toml").controller()
    np.testing.assert_array_equal(np.ravel(c.gains), expect)


@pytest.mark.parametrize(
    ("keys", "message"),
    [
        ("gains_controller = 'fuzzy_pid'", r'holds gains for more than one path: set gains_path = one of "infinity", '
         r'"star"'),
        ("gains_path = 'star'", r'more than one controller: set gains_controller = one of "fuzzy_pid", '
         r'"fuzzy_pid_ff", "kanayama"'),
        ("gains_path = 'heart'\ngains_controller = 'pid'", r'gains_path: .* has no path "heart"; choose one of'),
        ("feedforward = false\ngains_path = 'star'\ngains_controller = 'fuzzy_pid_ff'",
         r"feedforward: .* set feedforward = true"),
        ("gains_path = 'star'\ngains_controller = 'kanayama'", r'kind: .* set kind = "kanayama"'),
    ],
)
def test_gains_from_reproduce_results_must_choose(tmp_path, keys, message):
    _reproduce_results(tmp_path)
    (tmp_path / "c.toml").write_text(f"[controller]\ngains_from = 'res/results.json'\n{keys}\n")
    with pytest.raises(config.ConfigError, match=message):
        config.load(tmp_path / "c.toml").controller()


def test_gains_from_another_file_names_what_it_reads(tmp_path):
    (tmp_path / "x.json").write_text('{"gains": [1, 2, 3]}')
    (tmp_path / "c.toml").write_text("[controller]\ngains_from = 'x.json'\n")
    with pytest.raises(config.ConfigError, match=r"gains_from: .* expected what `fpid tune` writes"):
        config.load(tmp_path / "c.toml").controller()


# -- every controller and every path from TOML ----------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("kind = 'kanayama'\ngains = [1, 16]", r'\[controller\] gains: kind = "kanayama" takes 3 gains \(kx, ky, '
         r"ktheta\), got 2"),
        ("kind = 'kanayama'\ngains = [1, 16, 4, 4]", r"takes 3 gains \(kx, ky, ktheta\), got 4"),
        ("kind = 'pid'\ngains = [1, 2, 3]", r'kind = "pid" takes 18 gains \(kp_x_L, ki_x_L, ..., kd_theta_R\), got 3'),
        ("kind = 'kanayama'", r'kind = "kanayama" needs gains = \[...\] \(3 numbers: kx, ky, ktheta\) or gains_from'),
        ("kind = 'kanayama'\nerror_frame = 'global'\ngains = [1, 2, 3]", r'\[controller\] error_frame: kind = '
         r'"kanayama" always has error_frame = "robot": remove error_frame \(or set it to "robot"\)'),
        ("kind = 'kanayama'\nfeedforward = false\ngains = [1, 2, 3]", r"always has feedforward = true"),
        ("kind = 'kanayama'\nkx = 3\ngains = [1, 2, 3]", r"\[controller\] kx: unknown key"),
        ("kind = 'pid'\nfis = 'a.fis'\ngains = []", r'\[controller\] fis: applies to kind = "fuzzy_pid" only, not "pid": '
         "remove it"),
        ("kind = 'pid'\nfeedforward = 'no'", r'feedforward: must be true or false, got "no"'),
        ("gains = [1, 2]\ngains_from = 'r.json'", r"gains_from: gains and gains_from are both set: keep one"),
        ("gains = [1, 2]\ngains_path = 'star'", r"gains_path: only applies with gains_from"),
    ],
)
def test_controller_keys_that_do_not_apply_say_what_to_change(text, message):
    with pytest.raises(config.ConfigError, match=message):
        config.loads(f"[controller]\n{text}\n", "x.toml").controller()


def test_kanayama_takes_the_keys_it_agrees_with():
    k = config.loads("[controller]\nkind = 'kanayama'\nerror_frame = 'robot'\nfeedforward = true\n"
                     "gains = [1, 2, 3]\n").controller()
    assert isinstance(k, fpid_core.Kanayama)
    assert config.loads("[controller]\nkind = 'kanayama'\nerror_frame = 'robot'\n").controller_options() == {}


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("path = 'circle'", r'x.toml: \[reference\] radius is required for path = "circle" \(its keys: radius, speed,'),
        ("path = 'circle'\nradius = 1.0", r'\[reference\] speed is required for path = "circle"'),
        ("path = 'line'\nheading = 0.0\nspeed = 1.0", r'\[reference\] start is required for path = "line"'),
        ("path = 'line'\nstart = [0, 0]\nheading = 'chord'\nspeed = 1.0", r'heading must be a number, got "chord"'),
        ("path = 'lissajous'\nax = 1", r'\[reference\] ay is required for path = "lissajous"'),
        ("path = 'waypoints'\nspeed = 1", r'\[reference\] points is required for path = "waypoints"'),
        ("path = 'waypoints'\npoints = [[0, 0], [1, 1]]\nspeed = 1\nheading = 'chord'",
         r'\[reference\] heading: unknown key for path = "waypoints"'),
        ("path = 'samples'", r'\[reference\] file is required for path = "samples"'),
        ("path = 'circle'\nradius = 1\nspeed = 1\nclockwise = 'yes'", r'got "yes"'),
        ("start = [0, 0, 0]\ninitial_pose = [0, 0, 0]", r"start: start and initial_pose both set the start pose"),
    ],
)
def test_path_errors_name_the_missing_or_wrong_key(text, message):
    with pytest.raises(config.ConfigError, match=message):
        config.loads(f"[reference]\n{text}\n", "x.toml").reference()


def test_a_line_takes_its_own_start_and_the_pose_as_initial_pose():
    ref = config.loads("[reference]\npath = 'line'\nstart = [1.0, 2.0]\nheading = 0.0\nspeed = 0.5\n"
                       "initial_pose = [1.0, 1.5, 0.0]\n").reference()
    assert (ref.x[0], ref.y[0]) == (1.0, 2.0)
    np.testing.assert_array_equal(ref.initial_pose, (1.0, 1.5, 0.0))


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("[optimizer]\nname = 'pso'\nalpha = 0.5\n", r'\[optimizer\] alpha: applies to name = "firefly" only, not "pso"'),
        ("[optimizer]\nname = 'ga'\n", r'\[optimizer\] name: unknown optimizer "ga"'),
        ("[optimizer]\ngenerashuns = 3\n", r"generashuns: unknown key for name = \"firefly\" \(did you mean 'generations'"),
        ("[cost]\nn = 3\n", r"\[cost\] n: unknown key"),
        ("[output]\nfolder = 'x'\n", r"output: unknown section"),
    ],
)
def test_tuning_sections_refuse_keys_they_do_not_use(text, message):
    with pytest.raises(config.ConfigError, match=message):
        config.loads(text, "x.toml").tune_options()


def test_api_errors_are_located_at_the_key_they_name():
    cfg = config.loads("[optimizer]\ngenerations = 0\n", "x.toml")
    err = cfg.api_error(ValueError("generations must be an integer >= 1, got 0"), ("optimizer", "cost"))
    assert str(err) == "x.toml: [optimizer] generations: generations must be an integer >= 1, got 0"
    cfg = config.loads("[cost]\nwindow = 'wide'\n", "x.toml")
    err = cfg.api_error(ValueError("window must be one of paper, strict; got 'wide'"), ("optimizer", "cost"))
    assert str(err) == 'x.toml: [cost] window: window must be one of paper, strict; got "wide"'


@pytest.mark.parametrize(
    ("value", "toml"),
    [(True, "true"), (False, "false"), ("a'b", '"a\'b"'), (1.5, "1.5"), (np.float64(0.2), "0.2"), (3, "3"),
     (math.inf, "inf"), (-math.inf, "-inf"), (math.nan, "nan"), ([1, "x", [True]], '[1, "x", [true]]'),
     ({"a": 1}, "{a = 1}")],
)
def test_values_in_messages_are_spelled_as_toml(value, toml):
    assert config.toml_value(value) == toml


# -- the default configuration's comments are true ------------------------------------------------------------


def _path_alternatives():
    """The ``#   path = "..."   key = value, ...   (notes)`` lines of the default, as TOML."""
    out = {}
    for line in default_config_text().splitlines():
        m = re.match(r"#\s+(path = \"(\w+)\")\s+(.*?)\s*(\(.*\))?$", line)
        if m:
            keys = re.split(r",\s+(?=\w+ = )", m.group(3))
            out[m.group(2)] = "\n".join([m.group(1), *keys])
    return out


def test_the_default_names_an_example_of_every_path():
    assert set(_path_alternatives()) | {"infinity", "star"} == set(config.PATHS)


@pytest.mark.parametrize(("name", "keys"), _path_alternatives().items())
def test_every_path_example_of_the_default_builds(tmp_path, name, keys):
    (tmp_path / "my_path.csv").write_text("t,x,y\n0,0,0\n1,1,0\n2,2,1\n3,3,3\n")
    text = default_config_text().replace('\npath = "infinity"', "\n" + keys)
    if name in ("line", "waypoints", "samples"):  # the default's comment: remove heading for these
        text = text.replace('heading = "chord"', "")
    if name == "samples":
        text = text.replace("dt = 0.1 ", "")
    (tmp_path / "c.toml").write_text(text)
    cfg = config.load(tmp_path / "c.toml")
    ref = cfg.reference()
    cfg.robot(ref)
    assert len(ref) > 3


def _commented_groups():
    """The default's commented-out settings: one line each, or the lines that only work together."""
    lines = default_config_text().splitlines()
    groups, k = [], 0
    while k < len(lines):
        line = lines[k]
        if line in ("# [[scenario]]", "# [cost]", "# [tune]") or line.startswith('# gains_from = "fpid-results'):
            n = 4 if line in ("# [[scenario]]", "# [cost]") else 2 if line == "# [tune]" else 3
            groups.append(lines[k:k + n])
            k += n
            continue
        if re.match(r"# \w+ = ", line):
            groups.append([line])
        k += 1
    return groups


@pytest.mark.parametrize("group", _commented_groups(), ids=lambda g: g[0][2:].split(" =")[0])
def test_every_commented_setting_of_the_default_works(tmp_path, group):
    """Uncommenting any commented setting (with the file it names) gives a configuration that builds."""
    from fpid_core import paper_flc, write_fis
    from fpid_core.control import Controller

    write_fis(paper_flc(), tmp_path / "my_controller.fis")
    (tmp_path / "fpid-tune").mkdir()
    _tuned(tmp_path / "fpid-tune", feedforward=True)  # as the default configuration's controller
    _protocol_results(tmp_path)
    text = default_config_text()
    for line in group:
        text = text.replace("\n" + line + "\n", "\n" + line[2:] + "\n", 1)
    if group[0].startswith('# gains_from = "fpid-results'):  # the comment: fuzzy_pid_ff needs feedforward
        text = text.replace("\n# feedforward = true", "\nfeedforward = true", 1)
    if "[10.0, 64.0, 16.0]" in group[0]:  # the comment gives these as kanayama's
        text = text.replace('kind = "fuzzy_pid"', 'kind = "kanayama"')
    (tmp_path / "c.toml").write_text(text)
    cfg = config.load(tmp_path / "c.toml")
    ref = cfg.reference()
    cfg.robot(ref)
    assert len(cfg.scenarios(ref)) == (2 if group[0] == "# [[scenario]]" else 1)
    cfg.tune_options()
    cfg.controller_options()
    assert cfg.fis_tuning() == ({"tune": ("gains", "mf")} if group[0] == "# [tune]" else {})
    if "gains" in group[0]:
        assert isinstance(cfg.controller(), Controller)


@pytest.mark.parametrize(
    ("old", "new"),
    [
        ('heading = "chord"', 'heading = "tangent"'),
        ('# start = "robust"', "start = [0.7, -0.1, 1.5]"),
        ('wheel_sign = "left_minus_right"', 'wheel_sign = "standard"'),
        ('type = "none"', 'type = "wheel_sine"'),
        ('kind = "fuzzy_pid"', 'kind = "pid"'),
        ('kind = "fuzzy_pid"', 'kind = "kanayama"'),
        ('error_frame = "robot"', 'error_frame = "global"'),
        ('# [cost]\n# window = "after_first_update"', '[cost]\nwindow = "all_samples"'),
        ('# name = "firefly"', 'name = "pso"\nchi = 0.7298'),
        ('recipe = "default"', 'recipe = "literal"'),
    ],
)
def test_every_alternative_value_the_default_mentions_works(old, new):
    text = default_config_text().replace(old, new, 1)
    if "pso" in new:  # the comment: pso takes chi, c1, c2 instead of alpha, beta_min, gamma
        text = re.sub(r"\n(alpha|beta_min|gamma) = .*", "", text)
    cfg = config.loads(text, "my.toml")
    ref = cfg.reference()
    cfg.robot(ref)
    cfg.scenarios(ref)
    cfg.controller_options()
    name, options = cfg.tune_options()
    fpid_core.tune(fpid_core.trajectories.infinity(duration=2.0), cfg.controller_kind(), name, **{**options, "n": 2,
                   "generations": 1}, **cfg.controller_options(), progress=False, compare_baseline=False)


# -- gains_from reads as load_result does --------------------------------------------------------------------

GAINS_FROM = """\
import sys
from fpid_core.cli import config
try:
    config.load(sys.argv[1]).controller()
except config.ConfigError as e:
    print("refused:", e)
"""


def test_gains_from_refuses_a_fifo_and_deep_json_as_load_result_does(tmp_path):
    import os
    import subprocess
    import sys

    os.mkfifo(tmp_path / "fifo.json")
    (tmp_path / "deep.json").write_text("[" * 100_000 + "]" * 100_000)
    for name, expected in (("fifo.json", "is a FIFO, not a regular file"), ("deep.json", "nested deeper than 100")):
        (tmp_path / "c.toml").write_text(f"[controller]\ngains_from = '{name}'\n")
        # A child, so that a regression blocks (the FIFO) or recurses there, within a timeout, not in the suite.
        out = subprocess.run([sys.executable, "-c", GAINS_FROM, str(tmp_path / "c.toml")], capture_output=True,
                             text=True, timeout=120)
        assert out.stdout.startswith("refused: ") and expected in out.stdout, (out.stdout, out.stderr[-2000:])
        assert "gains_from" in out.stdout and name in out.stdout


def test_result_files_are_bounded_and_of_fpid_s_own_format(tmp_path):
    import json

    from fpid_core import _io, load_result, override_limits
    from fpid_core.report import read_results

    _, file = _tuned(tmp_path, "kanayama")
    with override_limits(json_bytes=100):
        with pytest.raises(ValueError, match=r"the size of result file .* in bytes is \d+, more than the limit of 100 "
                                             r"\(json_bytes\)"):
            load_result(file)
    sparse = tmp_path / "huge.json"
    with open(sparse, "wb") as f:
        f.truncate(3 * 2**30)  # 3 GiB of nothing: refused from its size, never read
    with pytest.raises(ValueError, match=r"more than the limit of \d+ \(json_bytes\)"):
        load_result(sparse)
    doc = json.loads(file.read_text())
    del doc["sha256"]
    file.write_text(json.dumps({**doc, "schema": "fpid-other/9"}))
    with pytest.raises(ValueError, match=r"result.json' is not an fpid tuning file"):
        load_result(file)
    # Sealed, but with a key fpid does not write: another writer's file.
    file.write_text(_io.dumps_envelope("fpid-tune-result/2", {**doc, "origin": "elsewhere"}))
    with pytest.raises(ValueError, match=r"it has the key\(s\) 'origin', which fpid does not write"):
        load_result(file)
    (tmp_path / "c.toml").write_text("[controller]\nkind = 'kanayama'\ngains_from = 'result.json'\n")
    with pytest.raises(config.ConfigError, match=r"gains_from: .*'origin', which fpid does not write"):
        config.load(tmp_path / "c.toml").controller()
    (tmp_path / "results.json").write_text(json.dumps({"schema": "fpid-other/9", "runs": {}}))
    with pytest.raises(ValueError, match=r"has schema 'fpid-other/9'; this fpid reads 'fpid-results/1'"):
        read_results(tmp_path / "results.json")
