"""tunnel benchmarks: one command, a table on stdout and a JSON file.

    python benchmarks/run.py [--quick] [--json FILE]

Sections (every timing next to a baseline measured in the same run):

1. kernel     induction-kernel throughput (segment-point interactions per
              second; 63 flops per interaction counted from the formula of
              `tunnel.aero.induction.segment_velocity`) for the numpy and the numba
              paths, against numpy's 2000 x 2000 float64 matmul (GFLOP/s).
2. step       `tunnel.aero.step.step` time per step and per case-step against
              spanwise panels, retained wake rows and batched cases, on a
              rectangular wing (linear section) with a synthetic wake; the
              compiled path (as shipped) and the numpy reference; growth law
              t = t0 + b * (control points x wake segments).
3. main job   `tunnel roll-osc specimens/basic_wing.toml` as a subprocess,
              as shipped (HDF5 and PNGs), without PNGs, and on the numpy path
              (TUNNEL_NUMBA=0): median wall time of 3 and peak RSS (from
              /usr/bin/time, which sees only the child after exec).
4. steady     steady nonlinear solve of a 64-panel NACA 64(2)-415 wing at
              alpha 10 and 16 deg (time per solve).
5. pterasoftware  the same forced-roll rig on the same flat wing in
              PteraSoftware 5.1.0 (UVLM, 1 chordwise panel, prescribed wake, 80 steps per cycle)
              and in tunnel: Clp + Clbetadot sin(alpha) of the last cycle and
              the ratio of set-up + solve times, one case and a 21-angle sweep
              (PteraSoftware on a subset of the angles, extrapolated).  The two codes run
              in turn, each tunnel sample just before the PteraSoftware run it is paired
              with: the one-case ratio is the median of 3 pairs' ratios, the sweep's
              from 4 pairs (a tunnel sweep, then PteraSoftware at one angle).

PteraSoftware is an optional benchmark-only extra (``pip install .[bench]``);
the product never imports it.  No timing is asserted anywhere.
"""

from __future__ import annotations

import argparse
import functools
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tests.wings import linear_section, rectangular_wing  # noqa: E402
from tunnel.aero import (  # noqa: E402
    guesses,  # noqa: E402
    induction,
    kernels,
)
from tunnel.aero.model import build_model  # noqa: E402
from tunnel.aero.options import SolverOptions  # noqa: E402
from tunnel.aero.step import step as solver_step  # noqa: E402
from tunnel.aero.wake import WakeState, initial_wake, steady_wake  # noqa: E402

#: flops per segment-point interaction, counted from `segment_velocity`:
#: r1, r2 (6), r1 x r2 (9), |r1|, |r2| (2 x (5 + sqrt)), r0 (3),
#: r0 . (r1/|r1| - r2/|r2|) (6 div + 3 sub + 5), |r0|^2 (5), |r1 x r2|^2 (5),
#: denominator (5), f (1 div), v (3); sqrt and div counted as one flop each.
FLOPS_PER_INTERACTION = 63


def _best(fn, repeat=3, min_time=0.2):
    """Best time of ``repeat`` runs of fn() (each repeated to last >= min_time)."""
    fn()
    n = 1
    t = time.perf_counter()
    fn()
    one = time.perf_counter() - t
    n = max(1, int(min_time / max(one, 1e-9)))
    best = math.inf
    for _ in range(repeat):
        t = time.perf_counter()
        for _ in range(n):
            fn()
        best = min(best, (time.perf_counter() - t) / n)
    return best


# ---------------------------------------------------------------------------- 1. kernel


def bench_kernel(quick: bool) -> dict:
    rng = np.random.default_rng(0)
    n = 2000
    a, b = rng.normal(size=(n, n)), rng.normal(size=(n, n))
    t_mm = _best(lambda: a @ b, repeat=3, min_time=0.5)
    mm = 2 * n**3 / t_mm / 1e9
    P, R = (256, 256) if quick else (512, 1024)
    pts = rng.normal(size=(1, P, 3))
    cor = rng.normal(size=(1, R, 4, 3))
    core = np.full(R, 0.05)
    inter = P * R * 4
    out = {
        "matmul_n": n,
        "matmul_gflops": mm,
        "flops_per_interaction": FLOPS_PER_INTERACTION,
        "points": P,
        "rings": R,
        "paths": {},
    }
    paths = {"numpy ring_velocity": lambda: induction.ring_velocity(pts, cor, core)}
    if kernels.AVAILABLE:
        kernels.warm_up()
        paths["numba ring_field"] = lambda: kernels.ring_field(pts, cor, core)
        K, nn = R // 16, 16
        cw = cor.reshape(1, K, nn, 4, 3)
        st = rng.normal(size=(1, K, nn))
        pairs = np.array([[7 - i, 8 + i] for i in range(8)])
        paths["numba wake_velocity_sum"] = lambda: kernels.wake_velocity_sum(
            pts, cw, st, core[:nn], pairs, np.zeros(0, int)
        )
        paths["numpy wake_velocity_sum"] = lambda: kernels.wake_velocity_sum_numpy(
            pts, cw, st, core[:nn], pairs, np.zeros(0, int)
        )
    for name, fn in paths.items():
        t = _best(fn, repeat=3)
        rate = inter / t
        gf = rate * FLOPS_PER_INTERACTION / 1e9
        out["paths"][name] = {
            "seconds": t,
            "interactions_per_s": rate,
            "gflops": gf,
            "percent_of_matmul": 100 * gf / mm,
        }
    return out


# ---------------------------------------------------------------------------- 2. step


def _patch_numba(enable: bool):
    """Select the compiled path (as shipped) or the numpy reference path in this process."""
    kernels._MODULE = None if enable else False  # None: detect again (numba, TUNNEL_NUMBA)


def _step_setup(n_half: int, rows: int, cases: int):
    from tunnel.rigs.motions import RollOscillation

    spec = rectangular_wing(6.0, n_half, span=10.0, dihedral=math.radians(5.0))
    aero = build_model(spec, SolverOptions(), 30.0, 1.2)
    rig = RollOscillation(np.radians(np.linspace(0.0, 10.0, cases)), math.radians(15.0), 2 * math.pi * 0.3, 30.0)
    pose = rig.pose(0.4)
    dt = spec.reference_chord / (4 * 30.0)
    wake = initial_wake(aero, pose, dt, True)
    nodes = wake.nodes
    if nodes.shape[1] < rows:  # extend the synthetic flat wake
        step = nodes[:, 1:2] - nodes[:, 0:1]
        extra = nodes[:, -1:] + step * np.arange(1, rows - nodes.shape[1] + 1)[None, :, None, None, None]
        nodes = np.concatenate([nodes, extra], axis=1)
    nodes = nodes[:, :rows]
    rng = np.random.default_rng(1)
    gamma = 5.0 * (1 + 0.05 * rng.normal(size=(cases, rows, aero.lattice.n_panels)))
    wake = WakeState(nodes, gamma, True)
    speed = np.sqrt(np.sum(pose.velocity**2, axis=1))
    ag, gg = guesses.guess(aero, None, guesses.kinematic_alpha(aero, pose), speed)
    return aero, pose, wake, dt, ag, gg


def bench_step(quick: bool) -> dict:
    base = dict(n_half=16, rows=32, cases=8)
    if quick:
        grid = (
            [dict(base, n_half=h) for h in (8, 16, 32)]
            + [dict(base, rows=r) for r in (8, 64)]
            + [dict(base, cases=c) for c in (1, 21)]
        )
    else:
        grid = (
            [dict(base, n_half=h, cases=1) for h in (8, 16, 32, 64, 128)]
            + [dict(base, rows=r, cases=1) for r in (8, 16, 32, 64, 128, 256)]
            + [dict(base, cases=c) for c in (1, 8, 21, 64)]
        )
    seen, rows_out = set(), []
    for g in grid:
        key = (g["n_half"], g["rows"], g["cases"])
        if key in seen:
            continue
        seen.add(key)
        aero, pose, wake, dt, ag, gg = _step_setup(*key)
        n = aero.lattice.n_panels
        rec = {
            "n_half": key[0],
            "panels": n,
            "rows": key[1],
            "cases": key[2],
            "points": 2 * n,
            "segments": 4 * n * (key[1] + 1),
        }
        for label, enable in (("numpy", False), ("numba", True)):
            if enable and not kernels.AVAILABLE:
                continue
            _patch_numba(enable)
            fn = functools.partial(solver_step, aero, pose, wake, dt, ag, gg, density=1.2)
            t = _best(fn, repeat=2 if quick else 3, min_time=0.05)
            rec[f"{label}_step_s"] = t
            rec[f"{label}_case_step_s"] = t / key[2]
        _patch_numba(True)  # back to the shipped path
        rows_out.append(rec)
        print(
            f"  step n_half={key[0]:4d} rows={key[1]:4d} cases={key[2]:3d}: numpy {rec['numpy_step_s']:.4f} s"
            + (f", numba {rec['numba_step_s']:.4f} s" if "numba_step_s" in rec else ""),
            flush=True,
        )
    law = {}
    for label in ("numpy", "numba"):
        pts = [
            (r["points"] * r["segments"] * r["cases"], r[f"{label}_step_s"]) for r in rows_out if f"{label}_step_s" in r
        ]
        if len(pts) < 2:
            continue
        x, y = np.array(pts, float).T
        A = np.stack([np.ones_like(x), x], axis=1) / y[:, None]  # least squares on relative error
        (t0, b), *_ = np.linalg.lstsq(A, np.ones_like(y), rcond=None)
        pred = t0 + b * x
        law[label] = {
            "t0_s": float(t0),
            "s_per_point_segment": float(b),
            "departure": [float(v) for v in (y / pred - 1)],
        }
    return {"runs": rows_out, "growth_law": law}


# ---------------------------------------------------------------------------- 3. main job


def bench_main_job(quick: bool) -> dict:
    n = 1 if quick else 3
    out = {}
    variants = {
        "as shipped (HDF5 + PNG)": ({}, []),
        "as shipped, --no-png": ({}, ["--no-png"]),
        "numpy path, --no-png (TUNNEL_NUMBA=0)": ({"TUNNEL_NUMBA": "0"}, ["--no-png"]),
    }
    timer = ["/usr/bin/time", "-f", "%M"] if os.path.exists("/usr/bin/time") else []
    with tempfile.TemporaryDirectory() as tmp:
        for name, (env_extra, extra) in variants.items():
            env = dict(os.environ, **env_extra)
            walls, rss = [], []
            for i in range(n):
                args = (
                    timer
                    + [
                        sys.executable,
                        "-m",
                        "tunnel",
                        "roll-osc",
                        str(ROOT / "specimens/basic_wing.toml"),
                        "--out",
                        os.path.join(tmp, f"out{i}.h5"),
                    ]
                    + extra
                )
                t = time.perf_counter()
                p = subprocess.run(args, cwd=str(ROOT), capture_output=True, text=True, env=env)
                wall = time.perf_counter() - t
                if p.returncode != 0:
                    raise RuntimeError(f"main job failed ({p.returncode}): {p.stderr[-2000:]}")
                walls.append(wall)
                if timer:
                    rss.append(int(p.stderr.strip().splitlines()[-1]) / 1024)  # MiB
            out[name] = {
                "wall_s": walls,
                "median_wall_s": statistics.median(walls),
                "peak_rss_mib": max(rss) if rss else None,
            }
            print(
                f"  main job [{name}]: median {statistics.median(walls):.2f} s of "
                f"{[round(w, 2) for w in walls]}, peak {out[name]['peak_rss_mib']} MiB",
                flush=True,
            )
    return out


# ---------------------------------------------------------------------------- 4. steady


def bench_steady(quick: bool) -> dict:
    from tunnel.rigs.motions import FixedAttitude
    from tunnel.sections.files import read_section_csv
    from tunnel.specimen import Specimen, Surface

    sec = read_section_csv(ROOT / "specimens/sections/naca_64_2-415.csv", "naca_64_2_415")
    n_half = 32
    span, chord = 24.46, 4.0
    surf = Surface(
        "wing",
        "mirrored",
        np.zeros(3),
        span,
        math.radians(5.0),
        math.radians(3.5),
        0.0,
        np.linspace(0, 1, n_half + 1),
        np.full(2 * n_half, chord),
        tuple([sec.name] * 2 * n_half),
    )
    spec = Specimen("steady64", "ft-slug-s", span * chord, span, chord, np.zeros(3), (surf,), {sec.name: sec})
    V, rho = 103.0, 0.002377
    out = {"panels": 2 * n_half}
    for label, enable in (("numpy", False), ("numba", True)):
        if enable and not kernels.AVAILABLE:
            continue
        _patch_numba(enable)
        aero = build_model(spec, SolverOptions(), V, rho)
        for alpha in (10.0, 16.0):
            rig = FixedAttitude(np.radians([alpha]), np.zeros(1), np.zeros((1, 3)), V)
            pose = rig.pose(0.0)
            dt = chord / (4 * V)

            def solve(aero=aero, pose=pose, dt=dt):
                wake = steady_wake(aero, pose, dt)
                ag, gg = guesses.guess(aero, None, guesses.kinematic_alpha(aero, pose), np.full(1, V))
                return solver_step(aero, pose, wake, dt, ag, gg, steady=True, density=rho)

            res = solve()
            t = _best(solve, repeat=3, min_time=0.2)
            out[f"{label}_alpha{alpha:g}"] = {
                "seconds": t,
                "CL": float(res.coefficients["CL"][0]),
                "converged": bool(res.solution.converged[0]),
                "iterations": int(res.solution.iterations[0]),
            }
    _patch_numba(True)  # back to the shipped path
    return out


# ---------------------------------------------------------------------------- 5. PteraSoftware

SPAN, CHORD, DIHEDRAL_DEG, N_HALF = 7.455, 1.2192, 5.0, 8
V_PT, FREQ, AMP_DEG, CYCLES, RHO = 31.39, 0.3, 15.0, 3, 1.225
# Steps per cycle: 80, where both codes are converged in the step to what the comparison reads
# (benchmarks/peer_convergence.py: from 80 to 160 steps PteraSoftware's damping moves 0.3 %,
# tunnel's 0.02 %; at 40 PteraSoftware's is 1.5 % from its 80-step value).  `--peer-steps`.
STEPS = 80
#: tunnel's one case and sweep are timed as the median of this many runs (the same numbers each time)
ONE_CASE_REPEATS = 5
SWEEP_REPEATS = 3


def _tunnel_roll(alphas, n_half=None, steps=None):
    from tunnel.rigs.runs import OscillationParameters, run_oscillation

    n_half, steps = n_half or N_HALF, steps or STEPS

    # linear to 75 deg: the 40-deg mean angle plus the roll never leaves the linear range, as in the UVLM
    spec = rectangular_wing(
        SPAN / CHORD, n_half, span=SPAN, section=linear_section(linear_to_deg=75.0), dihedral=math.radians(DIHEDRAL_DEG)
    )
    params = OscillationParameters(
        "roll-osc",
        units="m-kg-s",
        alpha_deg=np.asarray(alphas, float),
        amplitude_deg=AMP_DEG,
        frequency_hz=FREQ,
        velocity=V_PT,
        density=RHO,
        cycles=CYCLES,
        steps_per_cycle=steps,
        discard_cycles=CYCLES - 1,
    )
    t = time.perf_counter()
    run = run_oscillation(spec, params, SolverOptions())
    return time.perf_counter() - t, np.asarray(run.reduction["Clp_plus_Clbetadot_sin_alpha"], float)


def _ptera_roll(ps, alpha, n_half=None, steps=None, chordwise=1):
    """PteraSoftware: the flat wing rolled about the geometry x axis through the root
    quarter chord (the body x axis), as one type-1 wing from left tip to right tip."""
    from tunnel.results import reduction

    n_half, steps = n_half or N_HALF, steps or STEPS
    t = time.perf_counter()
    L = SPAN / 2
    dy, dz = L * math.cos(math.radians(DIHEDRAL_DEG)), L * math.sin(math.radians(DIHEDRAL_DEG))
    af = ps.geometry.airfoil.Airfoil(name="naca0012")  # UVLM uses the camber line only: a flat plate
    WCS = ps.geometry.wing_cross_section.WingCrossSection
    xs = [
        WCS(airfoil=af, num_spanwise_panels=n_half, chord=CHORD, spanwise_spacing="uniform"),
        WCS(
            airfoil=af, num_spanwise_panels=n_half, chord=CHORD, Lp_Wcsp_Lpp=(0.0, dy, -dz), spanwise_spacing="uniform"
        ),
        WCS(airfoil=af, num_spanwise_panels=None, chord=CHORD, Lp_Wcsp_Lpp=(0.0, dy, dz)),
    ]
    # geometry axes: x aft, y right, z up; left-tip leading edge, root quarter chord at the CG
    wing = ps.geometry.wing.Wing(
        wing_cross_sections=xs,
        name="wing",
        Ler_Gs_Cgs=(-CHORD / 4, -dy, dz),
        num_chordwise_panels=chordwise,
        chordwise_spacing="uniform",
    )
    plane = ps.geometry.airplane.Airplane(wings=[wing], name="flat", s_ref=SPAN * CHORD, c_ref=CHORD, b_ref=SPAN)
    xsm = [ps.movements.wing_cross_section_movement.WingCrossSectionMovement(base_wing_cross_section=x) for x in xs]
    wm = ps.movements.wing_movement.WingMovement(
        base_wing=wing,
        wing_cross_section_movements=xsm,
        ampAngles_Gs_to_Wn_ixyz=(AMP_DEG, 0, 0),
        periodAngles_Gs_to_Wn_ixyz=(1 / FREQ, 0, 0),
        rotationPointOffset_Gs_Ler=(CHORD / 4, dy, -dz),
    )
    am = ps.movements.airplane_movement.AirplaneMovement(base_airplane=plane, wing_movements=[wm])
    op = ps.operating_point.OperatingPoint(rho=RHO, vCg__E=V_PT, alpha=float(alpha), beta=0.0)
    opm = ps.movements.operating_point_movement.OperatingPointMovement(base_operating_point=op)
    mv = ps.movements.movement.Movement(
        airplane_movements=[am], operating_point_movement=opm, delta_time=1 / (FREQ * steps), num_cycles=CYCLES
    )
    prob = ps.problems.UnsteadyProblem(movement=mv)
    solver = ps.unsteady_ring_vortex_lattice_method.UnsteadyRingVortexLatticeMethodSolver(prob)
    t_setup = time.perf_counter() - t
    solver.run(prescribed_wake=True, calculate_streamlines=False, show_progress=False)
    t_total = time.perf_counter() - t
    C = {"Cl": [], "Cn": [], "CY": []}
    theta = []
    for sp in prob.steady_problems:
        a, o = sp.airplanes[0], sp.operating_point
        T = np.asarray(o.T_pas_W_CgP1_to_BP1_CgP1)[:3, :3]
        MB = T @ np.asarray(a.moments_W_CgP1)
        FB = T @ np.asarray(a.forces_W)
        qs = o.qInf__E * SPAN * CHORD
        # rotation +theta about geometry x (aft) = right wing up = body roll -theta:
        # flip the sign to refer the response to phi = +A sin(omega t)
        C["Cl"].append(-MB[0] / (qs * SPAN))
        C["Cn"].append(-MB[2] / (qs * SPAN))
        C["CY"].append(-FB[1] / qs)
        theta.append(float(a.wings[0].angles_Gs_to_Wn_ixyz[0]))
    n_t = len(theta)
    t_s = np.arange(n_t) / (FREQ * steps)
    omega = 2 * math.pi * FREQ
    k = omega * SPAN / (2 * V_PT)
    expected = AMP_DEG * np.sin(omega * t_s)
    assert np.allclose(theta, expected, atol=1e-9), "PteraSoftware roll angle is not 15 sin(omega t)"
    red = reduction.roll_oscillation_derivatives(
        t_s, {key: np.array(v) for key, v in C.items()}, math.radians(AMP_DEG), omega, k, CYCLES - 1
    )
    return t_setup, t_total, float(red["Clp_plus_Clbetadot_sin_alpha"])


#: the peers' timing protocol: tunnel and PteraSoftware in turn, each tunnel sample taken just before
#: the PteraSoftware run it is paired with (the load of a shared machine moves within minutes)
ONE_CASE_PAIRS = 3
SWEEP_SUBSET_DEG = (0.0, 20.0, 40.0)


class _PteraWorker:
    """PteraSoftware in a process of its own (tunnel selects numba's workqueue threading layer
    for itself, for fork safety, which would slow PteraSoftware's kernels), kept running so
    that its runs can alternate with tunnel's: `run` sends it an angle and reads back
    (alpha, set-up s, total s, Clp + Clbetadot sin alpha)."""

    def __init__(self) -> None:
        self.proc = subprocess.Popen(
            [sys.executable, str(Path(__file__).resolve()), "--ptera-worker", "serve", "--peer-steps", str(STEPS)],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
        )
        self.started: dict | None = None

    def wait_started(self) -> dict:
        """import_s, warmup_s, threading_layer: read once the worker has warmed up."""
        if self.started is None:
            self.started = self._read()
        return self.started

    def _read(self):
        assert self.proc.stdout is not None
        line = self.proc.stdout.readline()
        if not line:
            raise RuntimeError(f"the PteraSoftware worker exited ({self.proc.wait()})")
        return json.loads(line)

    def run(self, alpha: float) -> list:
        assert self.proc.stdin is not None
        self.proc.stdin.write(f"{alpha!r}\n")
        self.proc.stdin.flush()
        return self._read()

    def close(self) -> None:
        if self.proc.stdin is not None:
            self.proc.stdin.close()
        self.proc.wait()


def bench_ptera(quick: bool) -> dict:
    out = {
        "rig": {
            "span_m": SPAN,
            "chord_m": CHORD,
            "dihedral_deg": DIHEDRAL_DEG,
            "panels": 2 * N_HALF,
            "alpha_deg": 5.0,
            "amplitude_deg": AMP_DEG,
            "frequency_hz": FREQ,
            "velocity": V_PT,
            "steps_per_cycle": STEPS,
            "cycles": CYCLES,
        }
    }
    import importlib.util

    ps = importlib.util.find_spec("pterasoftware")  # imported only in its own process (below)
    if ps is None:
        out["skipped"] = "pterasoftware not installed"
        print("  skipped: pterasoftware not installed")
    worker = _PteraWorker() if ps is not None else None  # its import and warm-up beside tunnel's (not timed)
    # tunnel warm-up (imports, numba cache load) reported separately
    sweep = np.arange(0.0, 41.0, 2.0)
    t = time.perf_counter()
    _tunnel_roll([5.0])  # warm-up of both sizes, not counted (PteraSoftware gets one too)
    _tunnel_roll(sweep)
    # on a cold kernel cache a child may still be compiling (`kernels.compile_beside`): its
    # processor is not the timed runs'.  Even then a process that compiled its kernels runs
    # them 2.5-2.7x slower than one that loads them from the cache (README section 28): on a
    # fresh tree, time the second run
    kernels.await_every_compiled()
    out["tunnel_warmup_s"] = time.perf_counter() - t

    def one_case():
        # the median of repeated runs: one case is a tenth of a second, and on a shared machine
        # one sample of it varies by a factor of two (PteraSoftware's 3-4 s run by a few per cent)
        ones = [_tunnel_roll([5.0]) for _ in range(ONE_CASE_REPEATS)]
        return statistics.median(t for t, _ in ones), ones[0][1]

    def whole_sweep():
        return _tunnel_roll(sweep)

    pairs, subset = (1, SWEEP_SUBSET_DEG[1:2]) if quick else (ONE_CASE_PAIRS, SWEEP_SUBSET_DEG)
    if worker is None:  # tunnel alone
        t_one, clp_one = one_case()
        sweeps = [whole_sweep() for _ in range(SWEEP_REPEATS)]
        out["tunnel"] = {
            "one_case_s": t_one,
            "Clp_alpha5": float(clp_one[0]),
            "sweep_s": statistics.median(t for t, _ in sweeps),
            "sweep_runs_s": [t for t, _ in sweeps],
            "sweep_alpha_deg": sweep.tolist(),
            "sweep_Clp": sweeps[0][1].tolist(),
        }
        return out
    started = worker.wait_started()
    # in turn: [tunnel's one case, PteraSoftware at 5 deg, tunnel's sweep] x pairs, then
    # [tunnel's sweep, PteraSoftware at a] for the subset's angles a.  The one-case ratio is the
    # median of the pairs' ratios; the sweep's is 21 x the mean PteraSoftware run over the angles
    # (5 deg: its first run) over the mean of the tunnel sweeps taken beside those runs.
    try:
        one_pairs, sweep_pairs = [], []
        for _ in range(pairs):
            t_one, clp_one = one_case()
            ptera = worker.run(5.0)
            one_pairs.append((t_one, ptera))
            if not sweep_pairs:
                sweep_pairs.append((whole_sweep(), ptera))
        for a in subset:
            t_sweep = whole_sweep()
            sweep_pairs.append((t_sweep, worker.run(a)))
    finally:
        worker.close()
    (_, setup1, total1, clp1) = one_pairs[0][1]
    one_ratios = [p[2] / t for t, p in one_pairs]
    t_sweeps = [s[0] for s, _ in sweep_pairs]
    per_angle = statistics.mean(p[2] for _, p in sweep_pairs)
    out["tunnel"] = {
        "one_case_s": statistics.median(t for t, _ in one_pairs),
        "one_case_pairs_s": [t for t, _ in one_pairs],
        "Clp_alpha5": float(clp_one[0]),
        "sweep_s": statistics.mean(t_sweeps),
        "sweep_pairs_s": t_sweeps,
        "sweep_alpha_deg": sweep.tolist(),
        "sweep_Clp": sweep_pairs[0][0][1].tolist(),
    }
    out["pterasoftware_import_s"] = started["import_s"]
    out["pterasoftware_warmup_s"] = started["warmup_s"]
    out["pterasoftware_threading_layer"] = started["threading_layer"]
    out["pterasoftware"] = {
        "one_case_setup_s": setup1,
        "one_case_s": statistics.median(p[2] for _, p in one_pairs),
        "one_case_pairs_s": [p[2] for _, p in one_pairs],
        "Clp_alpha5": clp1,
        "subset_alpha_deg": list(subset),
        "subset_total_s": [p[2] for _, p in sweep_pairs[1:]],
        "subset_Clp": [p[3] for _, p in sweep_pairs[1:]],
        "sweep_s_extrapolated": per_angle * len(sweep),
        "note": f"sweep time extrapolated from {len(sweep_pairs)} runs x {len(sweep)} angles",
    }
    out["one_case_pair_ratios"] = one_ratios
    out["ratio_one_case"] = statistics.median(one_ratios)
    out["ratio_sweep"] = per_angle * len(sweep) / statistics.mean(t_sweeps)
    out["Clp_ratio_alpha5"] = clp1 / float(clp_one[0])
    return out


def _ptera_worker(mode: str) -> None:
    """Child process: PteraSoftware alone (its own numba threading layer).  After its import and
    warm-up it prints one JSON line, then for each angle read from stdin one JSON line
    (alpha, set-up s, total s, Clp + Clbetadot sin alpha), until stdin closes."""
    assert mode == "serve", mode
    t = time.perf_counter()
    import numba
    import pterasoftware as ps

    import_s = time.perf_counter() - t
    t = time.perf_counter()
    _ptera_roll(ps, 5.0)  # compilation / cache warm-up, not counted
    warmup_s = time.perf_counter() - t
    started = {"import_s": import_s, "warmup_s": warmup_s, "threading_layer": numba.threading_layer()}
    print(json.dumps(started), flush=True)
    for line in sys.stdin:
        alpha = float(line)
        print(json.dumps([alpha, *_ptera_roll(ps, alpha)]), flush=True)


# ---------------------------------------------------------------------------- report


def main(argv=None):
    global STEPS
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="smaller sizes, 1 main-job run, 2 PteraSoftware runs")
    ap.add_argument("--json", default="benchmarks/results.json", help="JSON output file")
    ap.add_argument("--only", default="kernel,step,main,steady,ptera", help="comma-separated sections")
    ap.add_argument("--ptera-worker", default=None, help=argparse.SUPPRESS)
    ap.add_argument("--peer-steps", type=int, default=STEPS, help="steps per cycle of the peers' roll rig")
    args = ap.parse_args(argv)
    STEPS = args.peer_steps
    if args.ptera_worker is not None:
        _ptera_worker(args.ptera_worker)
        return
    only = set(args.only.split(","))
    res = {
        "machine": {
            "platform": platform.platform(),
            "processor": platform.processor(),
            "cpus": os.cpu_count(),
            "python": sys.version.split()[0],
            "numpy": np.__version__,
            "numba": kernels.AVAILABLE,
        },
        "quick": args.quick,
    }
    t_all = time.perf_counter()
    if "kernel" in only:
        print("kernel ...", flush=True)
        res["kernel"] = k = bench_kernel(args.quick)
        print(
            f"\n== induction kernel ({k['points']} points x {k['rings']} rings x 4 segments; "
            f"{FLOPS_PER_INTERACTION} flops/interaction)"
        )
        print(f"  numpy matmul {k['matmul_n']}^2 float64: {k['matmul_gflops']:.1f} GFLOP/s")
        print(f"  {'path':28s} {'Minter/s':>10s} {'GFLOP/s':>8s} {'% matmul':>9s}")
        for name, v in k["paths"].items():
            print(
                f"  {name:28s} {v['interactions_per_s'] / 1e6:10.1f} {v['gflops']:8.2f} {v['percent_of_matmul']:8.1f}%"
            )
    if "step" in only:
        print("step ...", flush=True)
        res["step"] = s = bench_step(args.quick)
        print("\n== tunnel.aero.step.step (rectangular wing, linear section, synthetic wake)")
        print(
            f"  {'n/half':>6s} {'rows':>5s} {'cases':>5s} {'P x S':>10s} {'numpy s':>9s} {'/case':>9s} "
            f"{'numba s':>9s} {'/case':>9s} {'speed-up':>8s}"
        )
        for r in s["runs"]:
            nb = r.get("numba_step_s", float("nan"))
            print(
                f"  {r['n_half']:6d} {r['rows']:5d} {r['cases']:5d} {r['points'] * r['segments']:10d} "
                f"{r['numpy_step_s']:9.4f} {r['numpy_case_step_s']:9.4f} {nb:9.4f} "
                f"{r.get('numba_case_step_s', float('nan')):9.4f} {r['numpy_step_s'] / nb:8.1f}"
            )
        for label, law in s["growth_law"].items():
            dep = ", ".join(f"{d:+.0%}" for d in law["departure"])
            print(
                f"  growth law [{label}]: t = {law['t0_s'] * 1e3:.2f} ms + {law['s_per_point_segment'] * 1e9:.2f} ns"
                f" x cases x points x segments; departures: {dep}"
            )
    if "main" in only:
        print("main job ...", flush=True)
        res["main_job"] = m = bench_main_job(args.quick)
        print("\n== main job: tunnel roll-osc specimens/basic_wing.toml --no-png (whole process)")
        base = None
        for name, v in m.items():
            base = base or v["median_wall_s"]
            print(
                f"  {name:28s} median wall {v['median_wall_s']:7.2f} s  (x{v['median_wall_s'] / base:.2f})  "
                f"peak RSS {v['peak_rss_mib']:.0f} MiB"
            )
    if "steady" in only:
        print("steady ...", flush=True)
        res["steady"] = st = bench_steady(args.quick)
        print(f"\n== steady nonlinear solve, {st['panels']} panels, NACA 64(2)-415")
        for key, v in st.items():
            if isinstance(v, dict):
                print(
                    f"  {key:20s} {v['seconds'] * 1e3:8.1f} ms  CL {v['CL']:.4f}  it {v['iterations']}  "
                    f"converged {v['converged']}"
                )
    if "ptera" in only:
        print("pterasoftware ...", flush=True)
        res["pterasoftware"] = p = bench_ptera(args.quick)
        print(
            f"\n== forced roll, flat wing b {SPAN} m c {CHORD} m dihedral {DIHEDRAL_DEG:g} deg, {2 * N_HALF} panels, "
            f"+-{AMP_DEG:g} deg {FREQ} Hz, {V_PT} m/s, {STEPS} steps/cycle, {CYCLES} cycles"
        )
        tu = p["tunnel"]
        print(
            f"  tunnel:        one case {tu['one_case_s']:.2f} s, Clp+Clbdot sin a (alpha 5) {tu['Clp_alpha5']:.4f};"
            f" 21-angle sweep {tu['sweep_s']:.2f} s (warm-up {p['tunnel_warmup_s']:.2f} s)"
        )
        if "skipped" in p:
            print(f"  PteraSoftware: skipped: {p['skipped']}")
        else:
            q = p["pterasoftware"]
            print(
                f"  PteraSoftware: one case {q['one_case_s']:.2f} s (set-up {q['one_case_setup_s']:.2f} s), "
                f"Clp+Clbdot sin a (alpha 5) {q['Clp_alpha5']:.4f}; import {p['pterasoftware_import_s']:.2f} s"
            )
            print(
                f"                 sweep {q['sweep_s_extrapolated']:.1f} s ({q['note']}); subset alpha "
                f"{q['subset_alpha_deg']} Clp {[f'{c:.4f}' for c in q['subset_Clp']]}"
            )
            print(
                f"  time ratio PteraSoftware/tunnel: one case x{p['ratio_one_case']:.1f}, "
                f"sweep x{p['ratio_sweep']:.1f}; Clp ratio (alpha 5) {p['Clp_ratio_alpha5']:.3f}"
            )
    res["total_s"] = time.perf_counter() - t_all
    path = Path(args.json)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(res, indent=1, default=float))
    print(f"\nwrote {path} ({res['total_s']:.0f} s)")


if __name__ == "__main__":
    main()
