"""Fuzz suite (issue 14, item 5): hostile values for every input, through the command line.

Hypothesis draws specimen files, rig files, maneuver files, campaign files, tunnel-data CSV
files and option values, mixing small legal values (tiny runs: a 2 x 2-panel wing, one or
two angles, 2 cycles of at most 16 steps, flights of a few steps) with hostile ones (nan,
inf, 0, negative, 1e-300, 1e300, out-of-range angles, wrong types, unknown keys).  For every
input it asserts what the issue asks:

* the exit code is 0, 2 or 3;
* no traceback (an exception escaping the command line fails the test);
* exit 2 prints exactly one non-empty line;
* exit 2 leaves the output file that was there before byte-identical.

The seed is fixed and the budget small (`EXAMPLES` per input kind, besides each kind's legal
example), so every run draws the same inputs: 3 per kind in CI, 30 in the opt-in lane
(``python -m pytest --runslow``, about 90 s on two cores; tests/conftest.py sets
TUNNEL_FUZZ_EXAMPLES by the lane).  A deeper search by hand:
``TUNNEL_FUZZ_EXAMPLES=200 TUNNEL_FUZZ_RANDOM=1 python -m pytest tests/cli/test_fuzz.py``.
"""

from __future__ import annotations

import inspect
import json
import math
import os
from collections import Counter, defaultdict
from pathlib import Path

import pytest
from hypothesis import HealthCheck, example, given, seed, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from tests.conftest import ROOT, YANKEE
from tunnel.cli.main import app

SECTIONS = (ROOT / "specimens" / "sections").as_posix()
#: Examples per input kind; TUNNEL_FUZZ_EXAMPLES raises it for a deeper search by hand.
EXAMPLES = int(os.environ.get("TUNNEL_FUZZ_EXAMPLES", "3"))
SENTINEL = b"an earlier result that a refused run must not touch"

#: The draws are seeded (not derived from each test's source, so that reformatting a test
#: does not change what it draws); TUNNEL_FUZZ_RANDOM=1 draws afresh.
SEED = None if os.environ.get("TUNNEL_FUZZ_RANDOM") else int(os.environ.get("TUNNEL_FUZZ_SEED", "0"))
_SETTINGS = settings(
    max_examples=EXAMPLES,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)


def fuzz(max_examples: int = EXAMPLES):
    """The fuzz tests' settings and seed, with ``max_examples`` draws."""

    def apply(test):
        test = settings(_SETTINGS, max_examples=max_examples)(test)
        return test if SEED is None else seed(SEED)(test)

    return apply


FUZZ = fuzz()
runner = CliRunner()

#: Exit codes seen per fuzz test (checked by the last test: each drew legal and refused inputs).
OUTCOMES: dict[str, Counter] = defaultdict(Counter)

#: Hostile values for a file key (TOML) ...
HOSTILE = st.sampled_from(
    [
        math.nan,
        math.inf,
        -math.inf,
        0.0,
        -0.0,
        -1.0,
        1e-300,
        1e300,
        91.0,
        -91.0,
        1e9,
        -1e9,
        2.5,
        0,
        1,
        -3,
        "x",
        "",
        "0:x:1",
        True,
        [],
        [1.0],
        [1.0, "a"],
        {},
        {"a": 1},
    ]
)
#: ... and for an option (text as typed).
HOSTILE_TEXT = st.sampled_from(
    [
        "nan",
        "inf",
        "-inf",
        "0",
        "-0",
        "-1",
        "1e-300",
        "1e300",
        "91",
        "-91",
        "1e9",
        "abc",
        "",
        " ",
        "2.5",
        "-5",
        "0:x:1",
        "1,,2",
        "40:0:2",
        "0:40:0",
    ]
)


# --------------------------------------------------------------------------- TOML writing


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
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{json.dumps(k)} = {toml_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(v)


def toml_text(table: dict) -> str:
    return "".join(f"{json.dumps(k)} = {toml_value(v)}\n" for k, v in table.items())


def mutate(base: dict, keys: dict) -> st.SearchStrategy:
    """``base`` with some keys replaced by hostile values, some dropped, maybe one unknown key."""
    names = sorted(set(base) | set(keys))

    @st.composite
    def build(draw):
        table = dict(base)
        for k in draw(st.lists(st.sampled_from(names), max_size=3, unique=True)):
            choice = draw(st.integers(0, 2))
            if choice == 0:
                table[k] = draw(HOSTILE)
            elif choice == 1:
                table.pop(k, None)
            else:
                table[k] = draw(keys.get(k, HOSTILE))
        if draw(st.integers(0, 9)) == 0:
            table["bogus_key"] = 1.0
        return table

    return build()


# --------------------------------------------------------------------------- the checks


def check(args: list[str], out: Path | None, cwd: Path) -> int:
    """Invoke the command line; assert the issue's four properties; return the exit code."""
    if out is not None:
        out.write_bytes(SENTINEL)
    res = runner.invoke(app, args)
    caller = next(f.function for f in inspect.stack() if f.function.startswith("test_fuzz_"))
    OUTCOMES[caller][res.exit_code] += 1
    assert res.exception is None or isinstance(res.exception, SystemExit), (
        f"{args}: {type(res.exception).__name__}: {res.exception}"
    )
    assert res.exit_code in (0, 2, 3), f"{args}: exit {res.exit_code}: {res.output}"
    assert "Traceback" not in res.output, res.output
    if res.exit_code == 2:
        lines = [line for line in res.output.splitlines() if line.strip()]
        assert len(lines) == 1, f"{args}: {res.output}"
        if out is not None:
            assert out.read_bytes() == SENTINEL, f"{args}: the earlier output changed"
    return res.exit_code


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    return tmp_path_factory.mktemp("fuzz")


# --------------------------------------------------------------------------- specimens

TINY_WING = {
    "name": "fuzz wing",
    "units": "ft-slug-s",
    "reference": {"area": 40.0, "span": 10.0, "chord": 4.0, "moment_center": [0.0, 0.0, 0.0]},
    "sections": {"s": {"table": f"{SECTIONS}/naca_64_2-415.csv"}},
    "surfaces": [
        {
            "name": "wing",
            "kind": "mirrored",
            "root_quarter_chord": [0.0, 0.0, 0.0],
            "span": 10.0,
            "dihedral_deg": 5.0,
            "chords": [4.0, 4.0, 4.0, 4.0],
            "sections": "s",
        }
    ],
}
SURFACE_KEYS = {
    "span": st.sampled_from([10.0, 8.0]),
    "dihedral_deg": st.sampled_from([0.0, 90.0, -5.0]),
    "incidence_deg": st.sampled_from([0.0, 3.0, 89.9]),
    "sweep_deg": st.sampled_from([0.0, 30.0]),
    "chords": st.sampled_from([[4.0, 4.0], [4.0, -4.0], [4.0, 3.0, 3.0, 4.0], [4.0]]),
    "panels": st.sampled_from([2, 0, 20000]),
    "kind": st.sampled_from(["single", "mirrored", "x"]),
    "sections": st.sampled_from(["s", "nope", ["s"], ["s", "s", "s", "s"]]),
}


@st.composite
def specimens(draw):
    table = json.loads(json.dumps(TINY_WING))
    table["surfaces"][0] = draw(mutate(table["surfaces"][0], SURFACE_KEYS))
    if draw(st.booleans()):
        table["reference"] = draw(mutate(table["reference"], {}))
    if draw(st.integers(0, 4)) == 0:  # a second, identical surface
        table["surfaces"].append(dict(table["surfaces"][0], name="copy"))
    if draw(st.integers(0, 4)) == 0:
        table = draw(mutate(table, {"units": st.sampled_from(["m-kg-s", "SI"])}))
    return table


@FUZZ
@given(table=specimens(), command=st.sampled_from(["validate", "static", "show"]))
@example(table=TINY_WING, command="static")
def test_fuzz_specimen_files(work, table, command):
    path = work / "spec.toml"
    path.write_text(toml_text(table), encoding="utf-8")
    out = work / ("s.png" if command == "show" else "o.h5")
    args = {
        "validate": ["validate", str(path)],
        "static": ["static", str(path), "--alpha", "4", "--direction", "up", "--no-png", "--out", str(out)],
        "show": ["show", str(path), "--out", str(out)],
    }[command]
    check(args, None if command == "validate" else out, work)


@pytest.fixture(scope="module")
def wing(work):
    path = work / "wing.toml"
    path.write_text(toml_text(TINY_WING), encoding="utf-8")
    return str(path)


# --------------------------------------------------------------------------- options

SMALL = {
    "--alpha": ["4", "0,8", "8:0:-8", "-2"],
    "--amplitude": ["5", "15", "90"],
    "--frequency": ["0.3", "1", "2"],
    "--velocity": ["103", "50", "200"],
    "--cycles": ["2"],
    "--steps-per-cycle": ["8", "16"],
    "--wake-chords": ["2", "8"],
    "--far-wake": ["closure", "truncate"],
    "--beta": ["0", "5", "-90"],
    "--direction": ["up", "down", "both"],
    "--pb2v": ["0", "0.01"],
    "--qc2v": ["0", "-0.01"],
    "--rb2v": ["0"],
    "--start": ["steady", "impulsive"],
    "--seed": ["symmetric", "asymmetric"],
}
#: Integers that would be legal but long (1e9 cycles) are not drawn: run size is another check.
INT_HOSTILE = st.sampled_from(["0", "1", "-3", "abc", "2.5", "nan", ""])
OSC = [
    "--alpha",
    "--amplitude",
    "--frequency",
    "--velocity",
    "--cycles",
    "--steps-per-cycle",
    "--wake-chords",
    "--far-wake",
]
STATIC = [
    "--alpha",
    "--beta",
    "--direction",
    "--pb2v",
    "--qc2v",
    "--rb2v",
    "--start",
    "--seed",
    "--velocity",
    "--wake-chords",
    "--far-wake",
]


@st.composite
def option_lists(draw, names):
    args = []
    for name in draw(st.lists(st.sampled_from(names), min_size=1, max_size=4, unique=True)):
        if draw(st.booleans()):
            value = draw(st.sampled_from(SMALL[name]))
        elif name in ("--cycles", "--steps-per-cycle"):
            value = draw(INT_HOSTILE)
        else:
            value = draw(HOSTILE_TEXT)
        args += [name, value]
    return args


@FUZZ
@given(kind=st.sampled_from(["roll-osc", "pitch-osc"]), options=option_lists(OSC))
@example(kind="roll-osc", options=[])
def test_fuzz_oscillation_options(work, wing, kind, options):
    out = work / "o.h5"
    base = ["--alpha", "4", "--cycles", "2", "--steps-per-cycle", "16"]
    check([kind, wing, *base, *options, "--no-png", "--out", str(out)], out, work)


@FUZZ
@given(options=option_lists(STATIC))
@example(options=[])
def test_fuzz_static_options(work, wing, options):
    out = work / "o.h5"
    check(["static", wing, "--alpha", "4", "--direction", "up", *options, "--no-png", "--out", str(out)], out, work)


# --------------------------------------------------------------------------- rig files

ROLL_RIG = {
    "kind": "roll-osc",
    "units": "ft-slug-s",
    "velocity": 103.0,
    "alpha_deg": [4.0],
    "amplitude_deg": 10.0,
    "frequency_hz": 0.5,
    "cycles": 2,
    "steps_per_cycle": 16,
}
STATIC_RIG = {
    "kind": "static",
    "units": "ft-slug-s",
    "alpha_deg": {"start": 0.0, "stop": 4.0, "step": 4.0},
    "direction": "up",
    "beta_deg": 0.0,
}
RIG_KEYS = {
    "alpha_deg": st.sampled_from(
        [{"start": 0.0, "stop": 4.0}, {"start": 0.0, "stop": 4.0, "step": -1.0}, "0:4:4", [0.0, math.nan], 4]
    ),
    "kind": st.sampled_from(["pitch-osc", "static", "free-flight", "yaw-osc"]),
    "units": st.sampled_from(["m-kg-s", "SI"]),
    "far_wake": st.sampled_from(["closure", "open"]),
    "discard_cycles": st.sampled_from([1, 2, 0]),
    "seed_steps": st.sampled_from([0, 4, -1]),
    "direction": st.sampled_from(["up", "sideways"]),
    "start": st.sampled_from(["impulsive", "x"]),
}


@FUZZ
@given(table=st.one_of(mutate(ROLL_RIG, RIG_KEYS), mutate(STATIC_RIG, RIG_KEYS)))
@example(table=ROLL_RIG)
def test_fuzz_rig_files(work, wing, table):
    path = work / "rig.toml"
    path.write_text(toml_text(table), encoding="utf-8")
    out = work / "o.h5"
    command = "static" if table.get("kind") == "static" else "roll-osc"
    check([command, wing, "--rig", str(path), "--no-png", "--out", str(out)], out, work)


# --------------------------------------------------------------------------- maneuver files

MANEUVER = {
    "kind": "free-flight",
    "units": "ft-slug-s",
    "velocity": 103.0,
    "altitude": 3000.0,
    "alpha_deg": 10.0,
    "tail_incidence_deg": -9.0,
    "duration": 0.04,
    "dt": 0.02,
    "wake_chords": 2.0,
}
MANEUVER_KEYS = {
    "altitude": st.sampled_from([1e9, -1e6, 0.0, 80000.0]),
    "trim": st.sampled_from(["level", "glide", "x"]),
    "thrust": st.sampled_from(["none", "constant", "trim"]),
    "thrust_force": st.sampled_from([100.0, math.nan]),
    "rates_deg_s": st.sampled_from([[0.0, 0.0, 0.0], [1.0, 2.0], [math.inf, 0.0, 0.0]]),
    "tail_schedule": st.sampled_from(
        [
            [{"event": "stall", "tail_incidence_deg": -15.0}],
            [{"time": 0.02, "event": "stall", "tail_incidence_deg": 1.0}],
            [{"time": -1.0, "tail_incidence_deg": 1.0}],
            [{"time": 0.0}],
        ]
    ),
    "beta_deg": st.sampled_from([0.0, 89.0, 90.0]),
    "dt": st.sampled_from([0.02, 0.0, -0.01]),
    "duration": st.sampled_from([0.02, 0.0, -1.0]),
    "seed_steps": st.sampled_from([0, 1, -1, 2.5]),
    "integrator": st.sampled_from(["frozen", "euler"]),
    "density": st.sampled_from([0.002, 0.0]),
}


@fuzz(max(EXAMPLES // 2, 1))
@given(
    table=mutate(MANEUVER, MANEUVER_KEYS),
    options=st.lists(
        st.tuples(st.sampled_from(["--tail-incidence", "--dt", "--duration", "--seed-steps"]), HOSTILE_TEXT), max_size=1
    ),
)
@example(table=MANEUVER, options=[])
def test_fuzz_maneuver_files(work, table, options):
    path = work / "man.toml"
    path.write_text(toml_text(table), encoding="utf-8")
    out = work / "o.h5"
    extra = [x for pair in options for x in pair if not (pair[0] in ("--dt", "--duration") and pair[1] in ("1e-300",))]
    check(["fly", YANKEE, "--maneuver", str(path), *extra, "--no-png", "--out", str(out)], out, work)


# --------------------------------------------------------------------------- campaign files

CAMPAIGN_RUN = {"kind": "roll-osc", "alpha_deg": [4.0], "cycles": 2, "steps_per_cycle": 16}
CAMPAIGN_KEYS = {
    "frequency_hz": st.sampled_from([[0.3, 0.6], [0.3, -1.0], [], 0.5]),
    "amplitude_deg": st.sampled_from([[5.0, 120.0], 10.0]),
    "kind": st.sampled_from(["static", "yaw-osc"]),
    "label": st.sampled_from(["a b", "ok", ""]),
    "direction": st.sampled_from(["up"]),
    "rig": st.sampled_from(["nothere.toml"]),
}


@fuzz(max(EXAMPLES // 3, 1))
@given(
    run=mutate(CAMPAIGN_RUN, CAMPAIGN_KEYS),
    top=st.sampled_from([{}, {"png": "yes"}, {"strict": 1}, {"speciments": []}, {"root": ""}]),
)
@example(run=CAMPAIGN_RUN, top={})
def test_fuzz_campaign_files(work, wing, run, top):
    out = work / "campaign"
    table = {"name": "fuzz", "out": out.as_posix(), "specimens": [wing], "png": False, **top}
    path = work / "c.toml"
    path.write_text(toml_text(table) + "[[runs]]\n" + toml_text(run), encoding="utf-8")
    check(["batch", str(path), "--workers", "1", "--force"], None, work)


# --------------------------------------------------------------------------- tunnel-data CSV


@pytest.fixture(scope="module")
def static_result(work, wing):
    out = work / "static.h5"
    res = runner.invoke(app, ["static", wing, "--alpha", "0:8:4", "--direction", "up", "--no-png", "--out", str(out)])
    assert res.exit_code == 0, res.output
    return str(out)


CELL = st.sampled_from(["0", "4", "8", "0.5", "nan", "inf", "-inf", "", "x", "1e400", "4.0"])
HEADER = st.sampled_from(["alpha_deg,CL", "alpha_deg,CL,CD", "alpha_deg,alpha_deg", "CL", "alpha_deg,", "alpha_deg,Cq"])


@FUZZ
@given(
    source=st.sampled_from(["# source: fuzz\n", "", "# source:\n"]),
    header=HEADER,
    rows=st.lists(st.lists(CELL, min_size=1, max_size=3), max_size=4),
)
@example(source="# source: fuzz\n", header="alpha_deg,CL", rows=[["0", "0.5"], ["4", "0.8"]])
def test_fuzz_tunnel_csv(work, static_result, source, header, rows):
    data = work / "data.csv"
    data.write_text(source + header + "\n" + "".join(",".join(r) + "\n" for r in rows), encoding="utf-8")
    out = work / "cmp.png"
    check(["compare", static_result, str(data), "--out", str(out)], out, work)


def test_fuzz_drew_legal_and_refused_inputs():
    """Each input kind above reached both a completed run (exit 0) and a refusal (exit 2):
    its legal example (the unmutated base input, which must complete) and the draws exercise
    the solver and the checks, not only one of them."""
    if not OUTCOMES:
        pytest.skip("run with the fuzz tests above")
    print(dict(OUTCOMES))
    for name, codes in OUTCOMES.items():
        assert codes[0] > 0 and codes[2] > 0, f"{name}: {dict(codes)}"
