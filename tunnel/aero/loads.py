"""Loads of a solved step: vector Kutta-Joukowski at the bound-vortex midpoints, the
sections' drag and moment along the local flow, the bodies' loads, and coefficients."""

from __future__ import annotations

import numpy as np

from tunnel.aero import kernels
from tunnel.aero.induction import mirror_sum
from tunnel.frames import cross

#: The force and moment coefficients every step gives, wind axes for the forces.
COEFFICIENT_NAMES = ("CL", "CD", "CY", "Cl", "Cm", "Cn")


def loads(model, pose, sol, v_fixed_mid, A_mid, density, speed):
    """Body-axis force (C, 3), moment (C, 3) about the moment reference point, and
    coefficients, of the solution ``sol`` (`tunnel.aero.lifting_line.LiftingLineSolution`).

    ``v_fixed_mid`` (C, n, 3) and ``A_mid`` (C, n, n, 3): the known velocity and the
    bound rings' unit-strength velocities at the midpoints, body axes.  A segment
    induces nothing on its own line.
    """
    lat = model.lattice
    gamma = sol.circulation
    singles = model.system.singles
    V = v_fixed_mid + mirror_sum(A_mid * gamma[:, None, :, None], 2, lat.pairs, singles)
    seg = model.bound_b - model.bound_a  # (n, 3)
    f_kj = density * gamma[..., None] * cross(V, np.broadcast_to(seg, V.shape))
    Vc = sol.velocity
    uc = -(Vc[..., 0] * lat.chord_dir[:, 0] + Vc[..., 1] * lat.chord_dir[:, 1] + Vc[..., 2] * lat.chord_dir[:, 2])
    un = Vc[..., 0] * lat.normal[:, 0] + Vc[..., 1] * lat.normal[:, 1] + Vc[..., 2] * lat.normal[:, 2]
    vn2 = uc * uc + un * un
    _, _, cd, cm = kernels.section_evaluate(model.sections, lat.section, sol.alpha_eff)
    qa = 0.5 * density * vn2 * lat.chord * lat.width
    vn = np.sqrt(vn2)[..., None]
    drag_dir = (-uc[..., None] * lat.chord_dir + un[..., None] * lat.normal) / vn  # along the local flow
    f_drag = (qa * cd)[..., None] * drag_dir
    f = f_kj + f_drag
    r = np.broadcast_to(lat.midpoint - model.moment_center, f.shape)
    m = cross(r, f)
    if model.section_moment:
        pitch_axis = cross(lat.chord_dir, lat.normal)
        m = m + (qa * lat.chord * cm)[..., None] * pitch_axis
    force = mirror_sum(f, 1, lat.pairs, singles)
    moment = mirror_sum(m, 1, lat.pairs, singles)
    if model.bodies:  # fuselage: no circulation, its own loads (tunnel.aero.bodies)
        from tunnel.aero.bodies import body_loads

        f_b, m_b = body_loads(model.bodies, pose.velocity, pose.rates, density, model.moment_center)
        force, moment = force + f_b, moment + m_b
    return force, moment, coefficients(model, pose, force, moment, density, speed)


def coefficients(model, pose, force, moment, density, speed) -> dict:
    """CL, CD (wind axes of each case's velocity), CY, Cl, Cm, Cn (body axes), each (C,)."""
    v = pose.velocity
    alpha = np.arctan2(v[:, 2], v[:, 0])
    qs = 0.5 * density * speed**2 * model.reference_area
    vhat = v / speed[:, None]
    return {
        "CL": (force[:, 0] * np.sin(alpha) - force[:, 2] * np.cos(alpha)) / qs,
        "CD": -(force[:, 0] * vhat[:, 0] + force[:, 1] * vhat[:, 1] + force[:, 2] * vhat[:, 2]) / qs,
        "CY": force[:, 1] / qs,
        "Cl": moment[:, 0] / (qs * model.reference_span),
        "Cm": moment[:, 1] / (qs * model.reference_chord),
        "Cn": moment[:, 2] / (qs * model.reference_span),
    }
