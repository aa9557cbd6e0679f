"""Loads of a solved step: vector Kutta-Joukowski at the bound-vortex midpoints, the
sections' drag and moment along the local flow, the bodies' loads, and coefficients."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from tunnel.aero import kernels
from tunnel.aero.induction import mirror_sum
from tunnel.frames import cross

if TYPE_CHECKING:  # pragma: no cover
    from tunnel.aero.controls import Increments
    from tunnel.aero.lifting_line import LiftingLineSolution
    from tunnel.aero.model import Model
    from tunnel.frames import Pose

#: The force and moment coefficients every step gives, wind axes for the forces.
COEFFICIENT_NAMES = ("CL", "CD", "CY", "Cl", "Cm", "Cn")


def loads(
    model: Model,
    pose: Pose,
    sol: LiftingLineSolution,
    v_fixed_mid: np.ndarray,
    A_mid: np.ndarray,
    density: float,
    speed: np.ndarray,
    increments: Increments | None = None,
) -> tuple[np.ndarray, np.ndarray, dict]:
    """Body-axis force (C, 3), moment (C, 3) about the moment reference point, and
    coefficients, of the solution ``sol`` (`tunnel.aero.lifting_line.LiftingLineSolution`).

    ``increments``: the control surfaces' section drag and moment increments
    (`tunnel.aero.controls.Increments`, added to the table's cd and cm at the solved angle),
    or None.

    ``v_fixed_mid`` (C, n, 3) and ``A_mid`` (C, n, n, 3): the known velocity and the
    bound rings' unit-strength velocities at the midpoints, body axes.  A segment
    induces nothing on its own line.
    """
    lat = model.lattice
    gamma = sol.circulation
    _, _, cd, cm = kernels.section_evaluate(model.sections, lat.section, sol.alpha_eff)
    if increments is not None:
        cd, cm = cd + increments.cd, cm + increments.cm
    compiled = kernels.compiled()
    if compiled is not None and kernels.ready(compiled.panel_loads):  # one compiled call, the same bits
        axial = axial_components(model, pose, density) if model.axial_force is not None else None
        force, moment = _compiled_panel_loads(
            compiled, model, gamma, sol.velocity, v_fixed_mid, A_mid, cd, cm, axial, density
        )
    else:
        force, moment = _panel_loads(model, pose, sol, v_fixed_mid, A_mid, density, cd, cm)
    if model.bodies:  # fuselage: no circulation, its own loads (tunnel.aero.bodies)
        from tunnel.aero.bodies import body_loads

        f_b, m_b = body_loads(model.bodies, pose.velocity, pose.rates, density, model.moment_center)
        force, moment = force + f_b, moment + m_b
    return force, moment, coefficients(model, pose, force, moment, density, speed)


def _compiled_panel_loads(
    compiled: Any,
    model: Model,
    gamma: np.ndarray,
    velocity: np.ndarray,
    v_fixed_mid: np.ndarray,
    A_mid: np.ndarray,
    cd: np.ndarray,
    cm: np.ndarray,
    axial: np.ndarray | None,
    density: float,
) -> tuple[np.ndarray, np.ndarray]:
    """The panels' force and moment (C, 3) by `tunnel.aero.kernels._compiled_step.panel_loads`
    (``axial``: the body-x forces of `axial_components`, or None)."""
    C = gamma.shape[0]
    force, moment = np.empty((C, 3)), np.empty((C, 3))
    compiled.panel_loads(
        *_panel_loads_arguments(model, gamma, velocity, v_fixed_mid, A_mid, cd, cm, axial, density), force, moment
    )
    return force, moment


def _panel_loads_arguments(model, gamma, velocity, v_fixed_mid, A_mid, cd, cm, axial, density) -> tuple:
    """`panel_loads`' arguments before its outputs (the force and moment, (C, 3) each)."""
    lat = model.lattice
    f64 = np.ascontiguousarray
    return (
        f64(v_fixed_mid, dtype=float),
        f64(A_mid, dtype=float),
        f64(gamma, dtype=float),
        model.bound_a,
        model.bound_b,
        f64(velocity, dtype=float),
        lat.chord_dir,
        lat.normal,
        _per_panel(cd, gamma.shape),
        _per_panel(cm, gamma.shape),
        lat.chord,
        lat.width,
        lat.midpoint,
        np.asarray(model.moment_center, dtype=float),
        float(density),
        np.empty((0, 0)) if axial is None else f64(axial, dtype=float),
        axial is not None,
        bool(model.section_moment),
        lat.pairs,
        model.system.singles,
    )


def panel_loads_arguments(model: Model, v_fixed_mid: np.ndarray, A_mid: np.ndarray) -> tuple:
    """Arguments of the loads kernel of the types a step's call has (``v_fixed_mid``, ``A_mid``
    as `loads` takes them; zero loads otherwise): what a first run's compiling child compiles
    it for (`tunnel.aero.kernels.compile_beside`, from `tunnel.aero.influence.induce_fused`)."""
    z = np.zeros(A_mid.shape[:2])
    axial = z if model.axial_force is not None else None
    inputs = _panel_loads_arguments(model, z, np.ones(v_fixed_mid.shape), v_fixed_mid, A_mid, z, z, axial, 1.0)
    C = A_mid.shape[0]
    return (*inputs, np.empty((C, 3)), np.empty((C, 3)))


def _per_panel(x: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    """``x`` as a contiguous float array of ``shape`` (C, n), broadcast if it is not."""
    if x.shape != shape:
        x = np.broadcast_to(x, shape)
    return np.ascontiguousarray(x, dtype=float)


def _panel_loads(
    model: Model,
    pose: Pose,
    sol: LiftingLineSolution,
    v_fixed_mid: np.ndarray,
    A_mid: np.ndarray,
    density: float,
    cd: np.ndarray,
    cm: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """The panels' force and moment (C, 3) of `loads`, in numpy: the reference of the compiled
    `tunnel.aero.kernels._compiled_step.panel_loads` (the same operations, the same bits)."""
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
    qa = 0.5 * density * vn2 * lat.chord * lat.width
    vn = np.sqrt(vn2)[..., None]
    drag_dir = (-uc[..., None] * lat.chord_dir + un[..., None] * lat.normal) / vn  # along the local flow
    f_drag = (qa * cd)[..., None] * drag_dir
    f = f_kj + f_drag
    if model.axial_force is not None:  # the paper's drag: the body-x force from the static table
        f = axial_force(model, pose, f, density)
    r = np.broadcast_to(lat.midpoint - model.moment_center, f.shape)
    m = cross(r, f)
    if model.section_moment:
        pitch_axis = cross(lat.chord_dir, lat.normal)
        m = m + (qa * lat.chord * cm)[..., None] * pitch_axis
    return mirror_sum(f, 1, lat.pairs, singles), mirror_sum(m, 1, lat.pairs, singles)


def axial_force(model: Model, pose: Pose, f: np.ndarray, density: float) -> np.ndarray:
    """The panel forces ``f`` (C, n, 3) with their body-x components replaced by the static
    table's axial force (`tunnel.specimen.AxialForceTable`): panel i carries
    ``-q_i S (A_i / A) CA(alpha_i)``, A_i its area and A that of every panel, alpha_i and q_i the
    angle of attack (atan2 of the body z and x components) and dynamic pressure of its
    midpoint's motion through the air (rates included, induction not).  In a static test
    the panels' shares add up to the table's axial force, ``q S CA(alpha)``
    (docs/theory.md section 13)."""
    out = np.array(f, dtype=float, copy=True)
    out[..., 0] = axial_components(model, pose, density)
    return out


def axial_components(model: Model, pose: Pose, density: float) -> np.ndarray:
    """The panels' body-x forces (C, n) of `axial_force`, ``-q_i S (A_i / A) CA(alpha_i)``."""
    from tunnel.frames import point_velocity

    lat = model.lattice
    n = lat.n_panels
    v = point_velocity(pose, model.points[n:])  # (C, n, 3): the midpoints' motion through the air
    alpha = np.arctan2(v[..., 2], v[..., 0])
    q = 0.5 * density * (v[..., 0] ** 2 + v[..., 1] ** 2 + v[..., 2] ** 2)
    area = lat.chord * lat.width
    share = model.reference_area * area / float(np.sum(area))
    table = model.axial_force
    assert table is not None, "axial_force: the model has no axial force table"
    return -q * share * table(alpha)


def coefficients(
    model: Model, pose: Pose, force: np.ndarray, moment: np.ndarray, density: float, speed: np.ndarray
) -> dict:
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
