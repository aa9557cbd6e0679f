"""The compiled (numba) solver and induction agree with the numpy path.

The numpy path is the reference implementation; the compiled one repeats its
operations case by case.  Agreement is to round-off (the only difference is
the order in which numpy's pairwise summation and the compiled loops add the
same terms); mirror exactness holds in both (tests/aero/test_stall_and_symmetry.py
runs on whichever path is active).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tests.conftest import ROOT
from tunnel.aero import kernels
from tunnel.aero.options import SolverOptions
from tunnel.io.toml import load_specimen
from tunnel.rigs.runs import OscillationParameters, StaticParameters, run_oscillation, run_static

pytestmark = pytest.mark.skipif(kernels.compiled() is None, reason="numba not installed")


@pytest.fixture
def numpy_path(monkeypatch):
    def use():
        monkeypatch.setattr(kernels, "_MODULE", False)

    return use


def _roll(spec):
    params = OscillationParameters(kind="roll-osc", alpha_deg=np.array([4.0, 14.0, 18.0]), cycles=2, steps_per_cycle=24)
    return run_oscillation(spec, params, SolverOptions(wake_chords=6.0))


def test_compiled_roll_oscillation_equals_numpy(numpy_path):
    """The whole forced-roll run, through the stall: coefficients within 1e-9 (the
    solutions agree to the Newton tolerance, 1e-10, since both converge on the same
    branch from the same guesses), the reduced damping within 1e-8."""
    spec = load_specimen(ROOT / "specimens" / "yankee.toml")
    fast = _roll(spec)
    numpy_path()
    slow = _roll(spec)
    for a, b in zip(fast.cases, slow.cases):
        assert a.attrs["converged"] and b.attrs["converged"]
        for name in ("CL", "Cl", "Cm", "Cn", "CY"):
            assert np.max(np.abs(a.coefficients[name] - b.coefficients[name])) < 1e-9
    assert np.allclose(
        fast.reduction["Clp_plus_Clbetadot_sin_alpha"],
        slow.reduction["Clp_plus_Clbetadot_sin_alpha"],
        rtol=0,
        atol=1e-8,
    )


def test_compiled_static_sweep_equals_numpy(numpy_path):
    spec = load_specimen(ROOT / "specimens" / "basic_wing.toml")
    params = StaticParameters(alpha_deg=np.arange(10.0, 21.0, 2.0), direction="both", seed="asymmetric")
    fast = run_static(spec, params, SolverOptions())
    numpy_path()
    slow = run_static(spec, params, SolverOptions())
    for name in ("CL", "Cl", "Cm"):
        assert np.max(np.abs(fast.reduction[name] - slow.reduction[name])) < 1e-9


def test_fused_step_equals_call_by_call_through_the_stall(monkeypatch):
    """The whole forced-roll run through the stall, where steps fall back to relaxation and
    to the retry guesses: the fused step (resuming its first Newton pass) gives the bits
    of the call-by-call compiled path."""
    from tunnel.aero import influence

    spec = load_specimen(ROOT / "specimens" / "yankee.toml")
    fused = _roll(spec)

    def no_fused(*args):
        raise np.linalg.LinAlgError("the call-by-call path, as after a singular fused pass")

    monkeypatch.setattr(influence, "induce_fused", no_fused)
    calls = _roll(spec)
    assert any(c.attrs["iterations_max"] > 30 for c in calls.cases)  # the fallbacks ran
    for a, b in zip(fused.cases, calls.cases):
        for name in ("CL", "CD", "CY", "Cl", "Cm", "Cn"):
            assert np.array_equal(a.coefficients[name], b.coefficients[name]), name
        for name in ("gamma", "alpha_eff_deg", "stalled"):
            assert np.array_equal(a.panels[name], b.panels[name]), name
        assert np.array_equal(a.solver["iterations"], b.solver["iterations"])


@pytest.mark.skipif(not kernels.AVAILABLE, reason="numba not installed")
def test_kernel_cache_is_named_by_every_kernel_source(tmp_path):
    """numba keys a cached function on its own file only: the fused step, which calls the
    Newton iteration in another module, kept the old iteration after that module changed
    (found when the F2 own-angle term was added).  The cache directory is named by a hash
    of all the kernel sources, so a change in any of them gives a new one."""
    import shutil

    from tunnel.aero.kernels import _compiled

    here = Path(_compiled.__file__).resolve().parent
    for path in here.glob("_compiled*.py"):
        shutil.copy(path, tmp_path / path.name)
    before = _compiled._cache_dir(tmp_path)
    assert before == _compiled._cache_dir(tmp_path) and Path(before).parent == tmp_path / "__pycache__"
    newton = tmp_path / "_compiled_newton.py"
    newton.write_text(newton.read_text() + "\n# changed\n")
    assert _compiled._cache_dir(tmp_path) != before


@pytest.mark.skipif(not kernels.AVAILABLE, reason="numba not installed")
def test_compiled_kernels_are_found_in_their_cache():
    """Once the kernels are compiled, the first-run notice's check finds them in the cache
    directory `tunnel.aero.kernels._compiled` names (a check that looked elsewhere would print the
    "compiling" notice on every run)."""
    from tunnel.aero.kernels import cached as kernels_cached

    run_static(
        load_specimen(ROOT / "specimens" / "basic_wing.toml"),
        StaticParameters(alpha_deg=np.array([4.0])),
        SolverOptions(),
    )  # the fused step, compiled
    assert kernels_cached()
