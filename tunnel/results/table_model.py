"""A quasi-steady table model of the aerodynamics, assembled from result records.

The tables a flight simulator reads (JSBSim: `tunnel.io.jsbsim`), each from the runs that
measure it, each coefficient in body axes (CX, CY, CZ forces over q S; Cl, Cm, Cn moments
about the moment centre over q S b, q S c, q S b):

- static, C(alpha, beta): the static sweeps at each sideslip (the up sweep, branch 0: a table
  has one value per angle, so it keeps the branch a sweep from attached flow follows);
- pitch control, dC(alpha, i_t): the sweeps at beta = 0 with the all-moving tail at other
  incidences (``tail_incidence_deg``), less the sweep at the specimen's incidence (optional);
- control surfaces, dC(alpha, delta) per control: the sweeps at beta = 0 with that control
  alone deflected (``controls``), less the sweep without (optional);
- rates, dC/d(p b/2V), dC/d(q c/2V), dC/d(r b/2V) against alpha: roll from the forced roll
  oscillation's out-of-phase derivatives (Clp + Clbetadot sin alpha, ...), pitch from the
  forced pitch oscillation's (Cmq + Cmalphadot, CLq + CLalphadot, the lift increment normal to
  the velocity), yaw from a static sweep with a steady yaw rate (``rb2v``) less the sweep
  without; a static sweep with ``pb2v`` or ``qc2v`` stands in for a missing oscillation;
- rotary, dC(alpha, W) = C(alpha, 0, W) - C(alpha, 0, 0) with W = Omega b/2V the body rate's
  component along the velocity (optional).  With it the rate derivatives act on the rest of
  the rate only, w - W (2V/b) v_hat: the rotary data carry the coning part, nonlinear in W, and
  the derivatives the oscillatory part (Bihrle and Barnhart's model, NASA CR-132521, 1974).

Every table is resampled (linearly) onto the alpha grid of the static sweep at beta = 0,
the envelope, and must cover it: an axis that the runs do not cover raises `EnvelopeError`
naming it.  No file access; the records come with their file names and sha256.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from tunnel.results.records import RunRecord

__all__ = ["BODY", "EnvelopeError", "Source", "Table", "TableModel", "body_coefficients", "build_table_model"]

#: The body-axis coefficients of the tables.
BODY = ("CX", "CY", "CZ", "Cl", "Cm", "Cn")
_LATERAL = ("CY", "Cl", "Cn")


class EnvelopeError(ValueError):
    """The runs do not cover an axis of the table model: ``axis`` (alpha, beta, p, q, r, W,
    tail_incidence) and a one-line message."""

    def __init__(self, axis: str, message: str):
        super().__init__(f"{axis}: {message}")
        self.axis = axis
        self.message = message


@dataclass(frozen=True)
class Source:
    """A run a table comes from: its file as given, the file's sha256, what was taken from it."""

    path: str
    sha256: str
    what: str


@dataclass(frozen=True)
class Table:
    """One coefficient's term: values on the axes, times a rate factor.

    name: e.g. ``"CX_static"``; coefficient: one of `BODY`; axes: (axis name, breakpoints)
    pairs, ``alpha_deg`` first (others: ``beta_deg``, ``tail_incidence_deg``, ``omega_b2v``,
    ``control:<name>`` [deg]);
    values: shaped by the axes; factor: None, or the nondimensional rate it multiplies
    (``p``, ``q``, ``r``: p b/2V, q c/2V, r b/2V, or with rotary data their oscillatory parts);
    sources: the runs.
    """

    name: str
    coefficient: str
    axes: tuple
    values: np.ndarray
    factor: str | None
    sources: tuple
    description: str


@dataclass(frozen=True)
class TableModel:
    """The tables, the envelope (alpha and beta ranges [deg]) and what the model holds
    (``controls``: the names of the control surfaces with a table)."""

    tables: tuple
    alpha_range: tuple
    beta_range: tuple
    rotary: bool
    tail_incidence_deg: float | None  # the specimen's incidence of the tail, when the model has the control
    notes: tuple
    stall_alpha_deg: float | None = None  # the static sweep's first angle with a stalled wing panel
    controls: tuple = ()


def body_coefficients(
    alpha_deg: ArrayLike, beta_deg: ArrayLike, CL: ArrayLike, CD: ArrayLike, CY: ArrayLike
) -> tuple[np.ndarray, np.ndarray]:
    """CX, CZ (body axes) from the lift, drag and side force the rigs record.

    The rigs define CL = CX sin a - CZ cos a and CD = -(CX, CY, CZ) . v_hat with
    v_hat = (cos a cos b, sin b, sin a cos b); solved for CX and CZ (exact):
    CX = A cos a / cos b + CL sin a, CZ = A sin a / cos b - CL cos a, A = -CD - CY sin b.
    """
    a, b = np.radians(alpha_deg), np.radians(beta_deg)
    A = -np.asarray(CD) - np.asarray(CY) * np.sin(b)
    lift = np.asarray(CL)
    return A * np.cos(a) / np.cos(b) + lift * np.sin(a), A * np.sin(a) / np.cos(b) - lift * np.cos(a)


def _tail_incidence(record: RunRecord) -> float | None:
    """The specimen's incidence [deg] of its surface named 'tail' (None: it has none)."""
    try:
        spec = tomllib.loads(record.specimen_source)
    except tomllib.TOMLDecodeError:
        return None
    for s in spec.get("surfaces", []):
        if isinstance(s, dict) and s.get("name") == "tail":
            return float(s.get("incidence_deg", 0.0))
    return None


def _rig(record: RunRecord, key: str, default=0.0):
    v = record.rig.get(key, default)
    return default if v is None else v


@dataclass
class _Sweep:
    """A static sweep's body-axis coefficients against alpha (the up sweep, branch 0)."""

    alpha: np.ndarray
    values: dict
    source: Source
    beta: float
    incidence: float | None
    rates: tuple
    stall_alpha: float | None = None
    controls: tuple = ()  # ((name, deg), ...) of the deflections held, none zero


def _static_sweep(record: RunRecord, source: Source) -> _Sweep:
    red = record.reduction
    direction = np.asarray(red.get("direction", np.full(len(red["alpha_deg"]), "up")), dtype=str)
    branch = np.asarray(red.get("branch", np.zeros(len(red["alpha_deg"]))), dtype=int)
    keep = (direction == ("up" if np.any(direction == "up") else direction[0])) & (branch == 0)
    a = np.asarray(red["alpha_deg"], float)[keep]
    order = np.argsort(a)
    a = a[order]
    beta = float(_rig(record, "beta_deg"))
    col = {k: np.asarray(red[k], float)[keep][order] for k in ("CL", "CD", "CY", "Cl", "Cm", "Cn")}
    cx, cz = body_coefficients(a, np.full(a.shape, beta), col["CL"], col["CD"], col["CY"])
    values = {"CX": cx, "CY": col["CY"], "CZ": cz, "Cl": col["Cl"], "Cm": col["Cm"], "Cn": col["Cn"]}
    inc = record.rig.get("tail_incidence_deg")
    rates = tuple(float(_rig(record, k)) for k in ("pb2v", "qc2v", "rb2v"))
    controls = _controls(record.rig.get("controls"))
    return _Sweep(
        a, values, source, beta, None if inc is None else float(inc), rates, _stall_alpha(record, keep), controls
    )


def _controls(text) -> tuple:
    """The /rig ``controls`` attribute ("name=deg; ...", `tunnel.rigs.runs.record_controls`) as
    ((name, deg), ...), the zero ones left out."""
    if not text:
        return ()
    out = []
    for item in str(text).split(";"):
        name, _, deg = item.strip().partition("=")
        if name and float(deg) != 0.0:
            out.append((name.strip(), float(deg)))
    return tuple(sorted(out))


def _stall_alpha(record: RunRecord, keep: np.ndarray) -> float | None:
    """The lowest alpha [deg] of the kept cases at which a panel of the surface named 'wing'
    (every panel if there is none) is stalled; None if none is."""
    geo = record.panel_geometry
    names = [str(n) for n in np.atleast_1d(geo.get("surface_names", []))]
    surface = np.asarray(geo.get("surface", []))
    wing = (surface == names.index("wing")) if "wing" in names and surface.size else None
    angles = []
    for case, k in zip(record.cases, keep):
        stalled = case.panels.get("stalled")
        if not k or stalled is None:
            continue
        last = np.asarray(stalled)[-1].astype(bool)
        if np.any(last if wing is None else last[wing]):
            angles.append(float(case.attrs["alpha_deg"]))
    return min(angles) if angles else None


def _on(alpha: np.ndarray, x: np.ndarray, y: np.ndarray, axis: str, what: str) -> np.ndarray:
    """``y(x)`` resampled (linearly) onto the envelope grid ``alpha``; refused unless it covers it."""
    if x.size < 2 or x[0] > alpha[0] + 1e-9 or x[-1] < alpha[-1] - 1e-9:
        span = f"{x[0]:g} to {x[-1]:g} deg" if x.size else "no angle"
        raise EnvelopeError(axis, f"{what} covers alpha {span}, not the envelope's {alpha[0]:g} to {alpha[-1]:g} deg")
    return np.interp(alpha, x, y)


def build_table_model(runs: list[tuple[str, str, RunRecord]]) -> TableModel:
    """The table model of a set of runs, each given as (file as named, sha256, record).

    Raises `EnvelopeError` for the first axis the runs do not cover: ``alpha`` (no static
    sweep at beta = 0 with the specimen's tail), ``beta`` (no sweep at another sideslip),
    ``p``, ``q``, ``r`` (no run for that rate), or a table that does not span the envelope;
    ValueError for runs of different specimens.
    """
    if not runs:
        raise EnvelopeError("alpha", "no result files given")
    names = {rec.specimen_name for _, _, rec in runs}
    if len(names) > 1:
        raise ValueError(f"the runs are of different specimens ({', '.join(sorted(names))})")
    base_incidence = _tail_incidence(runs[0][2])
    sweeps: list[_Sweep] = []
    roll, pitch, rotary = [], [], []
    for path, sha, rec in runs:
        if rec.rig_kind == "static":
            if _rig(rec, "start", "steady") != "steady":
                continue
            sweeps.append(_static_sweep(rec, Source(path, sha, "static sweep")))
        elif rec.rig_kind == "roll-osc":
            roll.append((rec, Source(path, sha, "forced roll oscillation, out-of-phase derivatives")))
        elif rec.rig_kind == "pitch-osc":
            pitch.append((rec, Source(path, sha, "forced pitch oscillation, out-of-phase derivatives")))
        elif rec.rig_kind == "rotary":
            rotary.append((rec, Source(path, sha, "rotary balance at beta = 0")))

    def plain(s: _Sweep) -> bool:
        return s.rates == (0.0, 0.0, 0.0) and not s.controls

    def own_tail(s: _Sweep) -> bool:
        return s.incidence is None or (base_incidence is not None and abs(s.incidence - base_incidence) < 1e-12)

    base = [s for s in sweeps if plain(s) and own_tail(s) and s.beta == 0.0]
    if not base:
        raise EnvelopeError("alpha", "no static sweep at beta = 0 with the specimen's tail incidence")
    ref = base[0]
    alpha = ref.alpha
    notes: list[str] = []
    tables: list[Table] = []

    # static C(alpha, beta)
    by_beta: dict[float, _Sweep] = {}
    for s in sweeps:
        if plain(s) and own_tail(s):
            by_beta.setdefault(s.beta, s)
    if len(by_beta) < 2:
        raise EnvelopeError("beta", "no static sweep at a sideslip other than 0 (tunnel static --beta B)")
    if all(b >= 0 for b in by_beta) or all(b <= 0 for b in by_beta):
        for b, s in list(by_beta.items()):
            if b != 0.0:
                mirrored = {k: (-v if k in _LATERAL else v) for k, v in s.values.items()}
                by_beta[-b] = _Sweep(
                    s.alpha,
                    mirrored,
                    Source(s.source.path, s.source.sha256, "static sweep, mirrored in sideslip (a symmetric airplane)"),
                    -b,
                    s.incidence,
                    s.rates,
                )
        notes.append("static sweeps on one side of beta = 0 only: mirrored (the airplane taken as symmetric)")
    betas = np.array(sorted(by_beta))
    for c in BODY:
        grid = np.stack(
            [_on(alpha, by_beta[b].alpha, by_beta[b].values[c], "beta", f"the sweep at beta {b:g}") for b in betas],
            axis=1,
        )
        srcs = tuple({by_beta[b].source: None for b in betas})
        tables.append(
            Table(
                f"{c}_static",
                c,
                (("alpha_deg", alpha), ("beta_deg", betas)),
                grid,
                None,
                srcs,
                f"{c}(alpha, beta), static sweeps",
            )
        )

    # pitch control dC(alpha, i_t)
    tail: dict[float, _Sweep] = {}
    for s in sweeps:
        if plain(s) and s.beta == 0.0 and not own_tail(s) and s.incidence is not None:
            tail.setdefault(s.incidence, s)
    incidence = None
    if tail and base_incidence is not None:
        incidence = base_incidence
        incs = np.array(sorted(set(tail) | {base_incidence}))
        for c in BODY:
            cols = []
            for i in incs:
                if i == base_incidence:
                    cols.append(np.zeros(alpha.shape))
                else:
                    s = tail[i]
                    cols.append(
                        _on(alpha, s.alpha, s.values[c], "tail_incidence", f"the sweep at tail {i:g} deg")
                        - ref.values[c]
                    )
            srcs = tuple({**{ref.source: None}, **{tail[i].source: None for i in incs if i in tail}})
            tables.append(
                Table(
                    f"{c}_tail",
                    c,
                    (("alpha_deg", alpha), ("tail_incidence_deg", incs)),
                    np.stack(cols, axis=1),
                    None,
                    srcs,
                    f"d{c}(alpha, i_t): the tail at incidence i_t less the specimen's {base_incidence:g} deg",
                )
            )
    else:
        notes.append("no sweeps at other tail incidences: no pitch-control table")

    # control surfaces dC(alpha, delta), one table per control: the sweeps at beta = 0 with the
    # specimen's tail and that control alone deflected, less the plain sweep
    by_control: dict[str, dict[float, _Sweep]] = {}
    for s in sweeps:
        if s.rates == (0.0, 0.0, 0.0) and s.beta == 0.0 and own_tail(s) and len(s.controls) == 1:
            name, deg = s.controls[0]
            by_control.setdefault(name, {}).setdefault(deg, s)
    for name, runs_c in sorted(by_control.items()):
        degs = np.array(sorted(set(runs_c) | {0.0}))
        for c in BODY:
            cols = [
                np.zeros(alpha.shape)
                if d == 0.0
                else _on(
                    alpha, runs_c[d].alpha, runs_c[d].values[c], f"control {name}", f"the sweep at {name} {d:g} deg"
                )
                - ref.values[c]
                for d in degs
            ]
            srcs = tuple({**{ref.source: None}, **{runs_c[d].source: None for d in degs if d in runs_c}})
            tables.append(
                Table(
                    f"{c}_control_{name}",
                    c,
                    (("alpha_deg", alpha), (f"control:{name}", degs)),
                    np.stack(cols, axis=1),
                    None,
                    srcs,
                    f"d{c}(alpha, delta): the control {name} deflected delta [deg], less the sweep without",
                )
            )
    if not by_control:
        notes.append("no sweeps with a control deflected: no control-surface table")

    # rate derivatives
    def static_rate(k: int, axis: str):
        runs_k = [
            s
            for s in sweeps
            if s.beta == 0.0
            and own_tail(s)
            and s.rates[k] != 0.0
            and all(s.rates[j] == 0.0 for j in range(3) if j != k)
        ]
        if not runs_k:
            return None
        s = runs_k[0]
        out = {
            c: (_on(alpha, s.alpha, s.values[c], axis, "the sweep with the steady rate") - ref.values[c]) / s.rates[k]
            for c in BODY
        }
        return out, (ref.source, s.source)

    def merged(records, columns):
        a = np.concatenate([np.asarray(r.reduction["alpha_deg"], float) for r, _ in records])
        order = np.argsort(a, kind="stable")
        cols = {
            k: np.concatenate([np.asarray(r.reduction[v], float) for r, _ in records])[order]
            for k, v in columns.items()
        }
        a, first = np.unique(a[order], return_index=True)
        return a, {k: v[first] for k, v in cols.items()}, tuple(s for _, s in records)

    rates = {}
    if roll:
        a, cols, srcs = merged(
            roll,
            {
                "CY": "CYp_plus_CYbetadot_sin_alpha",
                "Cl": "Clp_plus_Clbetadot_sin_alpha",
                "Cn": "Cnp_plus_Cnbetadot_sin_alpha",
            },
        )
        d = {
            c: (_on(alpha, a, cols[c], "p", "the roll oscillation") if c in cols else np.zeros(alpha.shape))
            for c in BODY
        }
        rates["p"] = (d, srcs, "forced roll oscillation (Clp + Clbetadot sin alpha, ...; no longitudinal part)")
    elif (sr := static_rate(0, "p")) is not None:
        rates["p"] = (sr[0], sr[1], "static sweep with a steady roll rate (quasi-steady)")
    else:
        raise EnvelopeError("p", "no roll-osc run and no static sweep with pb2v != 0")
    if pitch:
        a, cols, srcs = merged(pitch, {"Cm": "Cmq_plus_Cmalphadot", "CL": "CLq_plus_CLalphadot"})
        cm = _on(alpha, a, cols["Cm"], "q", "the pitch oscillation")
        cl = _on(alpha, a, cols["CL"], "q", "the pitch oscillation")
        ar = np.radians(alpha)
        d = {c: np.zeros(alpha.shape) for c in BODY}
        d.update(CX=cl * np.sin(ar), CZ=-cl * np.cos(ar), Cm=cm)
        rates["q"] = (d, srcs, "forced pitch oscillation (Cmq + Cmalphadot; CLq + CLalphadot normal to the velocity)")
    elif (sr := static_rate(1, "q")) is not None:
        rates["q"] = (sr[0], sr[1], "static sweep with a steady pitch rate (quasi-steady)")
    else:
        raise EnvelopeError("q", "no pitch-osc run and no static sweep with qc2v != 0")
    if (sr := static_rate(2, "r")) is not None:
        rates["r"] = (sr[0], sr[1], "static sweep with a steady yaw rate (quasi-steady)")
    else:
        raise EnvelopeError("r", "no static sweep with rb2v != 0 (tunnel static --rb2v R)")
    # a symmetric airplane (the lateral coefficients of the plain sweep at beta = 0 exactly zero,
    # as the solver's mirror symmetry gives them): the longitudinal coefficients are even in p and r,
    # the lateral ones even in q, so those derivatives are zero (a one-sided steady-rate sweep would
    # give them its second-order part)
    symmetric = all(np.all(ref.values[c] == 0.0) for c in _LATERAL)
    if symmetric:
        notes.append("symmetric airplane: no longitudinal derivative in p or r, no lateral one in q")
    for k, (d, srcs, what) in rates.items():
        for c in BODY:
            zero = symmetric and ((k in "pr") != (c in _LATERAL))
            tables.append(
                Table(
                    f"{c}_{k}",
                    c,
                    (("alpha_deg", alpha),),
                    np.zeros(alpha.shape) if zero else d[c],
                    k,
                    tuple(srcs),
                    f"d{c}/d({k}-hat): " + ("zero by symmetry" if zero else what),
                )
            )

    # rotary dC(alpha, W)
    if rotary:
        rec, src = rotary[0]
        from tunnel.results.rotary import rotary_grid

        rgrid = rotary_grid(rec)
        sl = rgrid.at_beta(0.0)
        w = rgrid.omega_b2v
        if not np.any(w == 0.0):
            raise EnvelopeError("W", f"{src.path}: the rotary run has no Omega b/2V = 0 (the increments' origin)")
        k0 = int(np.nonzero(w == 0.0)[0][0])
        for c in BODY:
            inc = sl[c] - sl[c][:, k0 : k0 + 1]
            wcols = np.stack(
                [_on(alpha, rgrid.alpha_deg, inc[:, j], "W", "the rotary run") for j in range(len(w))], axis=1
            )
            tables.append(
                Table(
                    f"{c}_rotary",
                    c,
                    (("alpha_deg", alpha), ("omega_b2v", w)),
                    wcols,
                    None,
                    (src,),
                    f"d{c}(alpha, W): rotary balance, coning about the velocity vector",
                )
            )
        if len(rotary) > 1:
            notes.append(f"several rotary runs: only {rotary[0][1].path} is used")
    else:
        notes.append("no rotary run: the rate derivatives act on the whole body rates")
    return TableModel(
        tuple(tables),
        (float(alpha[0]), float(alpha[-1])),
        (float(betas[0]), float(betas[-1])),
        bool(rotary),
        incidence,
        tuple(notes),
        ref.stall_alpha,
        tuple(sorted(by_control)),
    )
