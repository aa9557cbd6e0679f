"""Fly an exported aircraft (`tunnel.io.jsbsim`) in the `jsbsim` package (the optional extra
``jsbsim``: ``pip install "tunnel[jsbsim]"``, jsbsim 1.3.3).

`fly_jsbsim` runs a `tunnel.config.maneuver.Maneuver` in JSBSim as `tunnel.flight.free_flight.fly`
runs it in the tunnel: the same initial state (speed, alpha, beta, theta = alpha + gamma,
phi, psi, body rates, altitude), time step, tail-incidence schedule (at times, or after the
stall or drop events with their delays, from the step after the event) and control-surface
histories (``fcs/tunnel/<name>-deg``).  What JSBSim cannot do
the same way, said once here:

- trim: JSBSim's trim needs an engine and a flight control system (jsbsim 1.3.3, FGTrim), which
  the exported aircraft does not have; a trimmed start takes alpha, tail incidence and thrust
  from `tunnel.flight.trim` (``thrust``: the external force along body x);
- the stall event of a tail schedule (``event = "stall"``): the tunnel's is the first step at
  which a wing panel passes its section's stall angle; here it is the first step at which the
  airplane's alpha passes the static sweep's first angle with a stalled wing panel (the
  property ``aero/tunnel/stall-alpha-deg`` of the file);
- the asymmetric seed (``seed_steps``): a table has one value per state, so there is no branch
  to seed; it is ignored;
- the density: JSBSim's standard atmosphere at the altitude (a maneuver's fixed ``density`` is
  not applied).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tunnel.conventions import convert

__all__ = ["JSBSimFlight", "fly_jsbsim", "load_aircraft"]


def _jsbsim():
    """The jsbsim package; `tunnel.extras.MissingExtra` (one line naming the extra) without it."""
    from tunnel.extras import require

    require("jsbsim", "flying an exported aircraft (tunnel.io.jsbsim_flight)")
    import jsbsim

    return jsbsim


def load_aircraft(xml_path, dt: float):
    """A `jsbsim.FGFDMExec` with the aircraft of ``xml_path`` (``<dir>/<name>/<name>.xml``) loaded.

    Raises ValueError (one line) if JSBSim does not load it."""
    jsbsim = _jsbsim()
    path = Path(xml_path).resolve()
    name, aircraft = path.stem, path.parent.parent
    fdm = jsbsim.FGFDMExec(str(aircraft), None)
    fdm.set_debug_level(0)
    if not fdm.load_model_with_paths(name, str(aircraft), str(aircraft), str(aircraft)):
        raise ValueError(f"{path}: JSBSim did not load the aircraft")
    fdm.set_dt(float(dt))
    return fdm


@dataclass
class JSBSimFlight:
    """Time histories of a JSBSim flight [s, deg, rad/s, velocity, length] and its events."""

    time: np.ndarray
    state: dict
    tail_incidence_deg: np.ndarray
    t_stall: float
    controls: dict  # name -> deflection [deg] per step
    t_drop: float = math.nan


_STATE = {
    "alpha_deg": "aero/alpha-deg",
    "beta_deg": "aero/beta-deg",
    "phi_deg": "attitude/phi-deg",
    "theta_deg": "attitude/theta-deg",
    "psi_deg": "attitude/psi-deg",
    "p": "velocities/p-rad_sec",
    "q": "velocities/q-rad_sec",
    "r": "velocities/r-rad_sec",
    "V": "velocities/vt-fps",
    "altitude": "position/h-sl-ft",
}


def fly_jsbsim(
    xml_path, man, units: str = "ft-slug-s", *, alpha_deg: float | None = None, tail_incidence_deg: float | None = None,
    thrust: float = 0.0,
) -> JSBSimFlight:  # fmt: skip
    """Fly the maneuver ``man`` in JSBSim (module docstring).

    Parameters
    ----------
    xml_path : path
        The exported aircraft's XML (`tunnel.io.jsbsim.write_aircraft`).
    man : tunnel.config.maneuver.Maneuver
        Its initial state, schedule, duration and dt; in ``units``.
    alpha_deg, tail_incidence_deg : float, optional
        The initial alpha and tail incidence [deg] (a trimmed start, `tunnel.flight.trim`);
        default the maneuver's (its tail incidence, else the aircraft's own tail).
    thrust : float
        Along body x [force, in ``units``], held.
    """
    fdm = load_aircraft(xml_path, man.dt)
    ft = lambda x: convert(float(x), "length", units, "ft-slug-s")  # noqa: E731
    alpha = man.alpha_deg if alpha_deg is None else alpha_deg
    fdm["ic/h-sl-ft"] = ft(man.altitude)
    fdm["ic/vt-fps"] = convert(float(man.velocity), "velocity", units, "ft-slug-s")
    fdm["ic/alpha-deg"] = alpha
    fdm["ic/beta-deg"] = man.beta_deg
    fdm["ic/theta-deg"] = alpha + man.gamma_deg
    fdm["ic/phi-deg"] = man.phi_deg
    fdm["ic/psi-true-deg"] = man.psi_deg
    for k, rate in zip("pqr", man.rates_deg_s):
        fdm[f"ic/{k}-rad_sec"] = math.radians(rate)
    if not fdm.run_ic():
        raise ValueError(f"{xml_path}: JSBSim refused the initial conditions")
    fdm["external_reactions/thrust/magnitude"] = convert(float(thrust), "force", units, "ft-slug-s")
    incidence = tail_incidence_deg if tail_incidence_deg is not None else man.tail_incidence_deg
    has_tail = "aero/tunnel/tail-incidence-deg" in "".join(fdm.query_property_catalog("tail-incidence"))
    if incidence is not None and not has_tail:
        raise ValueError(f"{xml_path}: the maneuver sets the tail incidence, the aircraft has no pitch-control table")
    has_stall = "stall-alpha" in "".join(fdm.query_property_catalog("stall-alpha"))
    stall_alpha = fdm["aero/tunnel/stall-alpha-deg"] if has_stall else None

    def set_tail(deg):
        if deg is not None:
            fdm["fcs/elevator-pos-rad"] = math.radians(deg)

    catalog = "".join(fdm.query_property_catalog("fcs/tunnel/"))
    for h in man.controls:
        if f"fcs/tunnel/{h.name}-deg" not in catalog:
            raise ValueError(f"{xml_path}: the maneuver's control {h.name!r} has no table in the aircraft")
    set_tail(incidence)
    timed = sorted([s for s in man.schedule if s.time is not None], key=lambda s: s.time)
    on_event = [s for s in man.schedule if s.event is not None]
    wanted = {s.event for s in on_event} | {h.event for h in man.controls if h.event is not None}
    if "stall" in wanted and stall_alpha is None:
        raise ValueError(f"{xml_path}: the maneuver's stall event needs the aircraft's stall alpha (none in the file)")
    if "drop" in wanted and getattr(man, "drop_bank_deg", None) is None:
        raise ValueError("drop_bank_deg: the maneuver's drop event needs it")
    n = int(round(man.duration / man.dt))
    rec = {k: [] for k in _STATE}
    tails: list[float] = []
    controls = {h.name: [] for h in man.controls}
    events: dict[str, tuple[int, float]] = {}
    applied: set[int] = set()
    current = incidence
    for k in range(n + 1):
        t = k * man.dt
        for s in timed:
            if s.time <= t + 1e-9 * man.dt:
                current = s.tail_incidence_deg
        for i, s in enumerate(on_event):  # from the step after the event, ``delay`` after it (as tunnel fly)
            seen = events.get(s.event)
            if i not in applied and seen is not None and k > seen[0] and t >= seen[1] + s.delay - 1e-9 * man.dt:
                current = s.tail_incidence_deg
                applied.add(i)
        set_tail(current)
        for h in man.controls:
            seen = events.get(h.event) if h.event is not None else None
            deg = h.at(t, None if seen is None else seen[1])
            fdm[f"fcs/tunnel/{h.name}-deg"] = deg
            controls[h.name].append(deg)
        for name, prop in _STATE.items():
            rec[name].append(fdm[prop])
        tails.append(current if current is not None else math.nan)
        if stall_alpha is not None and "stall" not in events and fdm["aero/alpha-deg"] > stall_alpha:
            events["stall"] = (k, t)
        drop = getattr(man, "drop_bank_deg", None)
        if drop is not None and "drop" not in events and abs(fdm["attitude/phi-deg"]) > drop:
            events["drop"] = (k, t)
        if k < n:
            fdm.run()
    state = {k: np.array(v, float) for k, v in rec.items()}
    for k in ("V", "altitude"):  # back to the maneuver's units
        q = "velocity" if k == "V" else "length"
        state[k] = np.array([convert(float(x), q, "ft-slug-s", units) for x in state[k]])
    return JSBSimFlight(
        np.arange(n + 1) * man.dt,
        state,
        np.array(tails, float),
        events["stall"][1] if "stall" in events else math.nan,
        {name: np.array(v, float) for name, v in controls.items()},
        events["drop"][1] if "drop" in events else math.nan,
    )
