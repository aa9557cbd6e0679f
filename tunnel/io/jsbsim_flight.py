"""Fly an exported aircraft (`tunnel.io.jsbsim`) in the `jsbsim` package (the optional extra
``jsbsim``: ``pip install "tunnel[jsbsim]"``, jsbsim 1.3.3).

`fly_jsbsim` runs a `tunnel.config.maneuver.Maneuver` in JSBSim as `tunnel.flight.free_flight.fly`
runs it in the tunnel: the same initial state (speed, alpha, beta, theta = alpha + gamma,
phi, psi, body rates, altitude), time step and tail-incidence schedule.  What JSBSim cannot do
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

__all__ = ["JSBSimFlight", "fly_jsbsim", "load_aircraft", "MissingExtra"]


class MissingExtra(RuntimeError):
    """The `jsbsim` package is not installed (the optional extra ``jsbsim``)."""


def _jsbsim():
    try:
        import jsbsim
    except ImportError:
        raise MissingExtra('the jsbsim package is not installed: pip install "tunnel[jsbsim]"') from None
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
    stall_alpha = fdm["aero/tunnel/stall-alpha-deg"] if "stall-alpha" in "".join(
        fdm.query_property_catalog("stall-alpha")
    ) else None  # fmt: skip

    def set_tail(deg):
        if deg is not None:
            fdm["fcs/elevator-pos-rad"] = math.radians(deg)

    set_tail(incidence)
    timed = sorted([s for s in man.schedule if s.time is not None], key=lambda s: s.time)
    on_stall = [s for s in man.schedule if s.event == "stall"]
    if on_stall and stall_alpha is None:
        raise ValueError(f"{xml_path}: the maneuver's stall event needs the aircraft's stall alpha (none in the file)")
    n = int(round(man.duration / man.dt))
    rec = {k: [] for k in _STATE}
    tails, t_stall = [], math.nan
    current = incidence
    for k in range(n + 1):
        t = k * man.dt
        for s in timed:
            if s.time <= t + 1e-9 * man.dt:
                current = s.tail_incidence_deg
        set_tail(current)
        for name, prop in _STATE.items():
            rec[name].append(fdm[prop])
        tails.append(current if current is not None else math.nan)
        if on_stall and math.isnan(t_stall) and fdm["aero/alpha-deg"] > stall_alpha:
            t_stall = t
            current = on_stall[-1].tail_incidence_deg  # from the next step, as the tunnel's event
        if k < n:
            fdm.run()
    state = {k: np.array(v, float) for k, v in rec.items()}
    for k in ("V", "altitude"):  # back to the maneuver's units
        q = "velocity" if k == "V" else "length"
        state[k] = np.array([convert(float(x), q, "ft-slug-s", units) for x in state[k]])
    return JSBSimFlight(np.arange(n + 1) * man.dt, state, np.array(tails, float), t_stall)
