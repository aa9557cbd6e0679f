"""The lattice and the steady initial wake of a specimen, in body axes (paper Figs. 1-2).

Domain code for the ``tunnel show`` picture (`tunnel.plots.geometry` draws it):
the flat initial wake rings that the static rig starts from, laid along the
free stream at one angle of attack.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["initial_wake_rows"]


def initial_wake_rows(specimen, alpha_deg: float = 10.0, wake_chords: float = 4.0, rows_per_chord: float = 1.0):
    """The lattice and the shedding line plus initial wake rows at ``alpha_deg``.

    Parameters
    ----------
    specimen : tunnel.specimen.Specimen
    alpha_deg : float
        Angle of attack of the free stream [deg].
    wake_chords : float
        Retained wake length [reference chords].
    rows_per_chord : float
        Wake rows per reference chord (the time step is ``c / (rows_per_chord V)``).

    Returns
    -------
    lattice : tunnel.aero.geometry.Lattice
    rows : ndarray, shape (R + 1, n_panels, 2, 3) [length]
        The shedding line, then each wake row: the two trailing corners of
        each panel's ring, in body axes about the specimen's origin.
    """
    from tunnel.aero.geometry import discretize
    from tunnel.aero.model import build_model
    from tunnel.aero.options import SolverOptions
    from tunnel.aero.wake import initial_wake, shedding_line
    from tunnel.frames import rotate_back
    from tunnel.rigs.motions import FixedAttitude

    lat = discretize(specimen)
    V = 1.0
    c = specimen.reference_chord
    dt = c / (rows_per_chord * V)
    opts = SolverOptions(wake_chords=wake_chords, core_radius=0.0)
    model = build_model(specimen, opts, V, 1.0, lattice=lat)
    rig = FixedAttitude(np.array([math.radians(alpha_deg)]), np.zeros(1), np.zeros((1, 3)), V)
    pose = rig.pose(0.0)
    wake = initial_wake(model, pose, dt, True)
    shed = shedding_line(model, pose, dt)
    rows = np.concatenate([shed[:, None], wake.nodes], axis=1)[0]  # (R+1, n, 2, 3) inertial
    rel = rows - pose.position[0]
    body = rotate_back(pose.rotation, rel.reshape(1, -1, 3)).reshape(rel.shape) + model.moment_center
    return lat, body
