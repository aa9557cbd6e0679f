"""One section in sinusoidal pitch, run through the lifting line in its 2-D limit.

The measured dynamic-stall loops of a section (a 2-D tunnel's pitch oscillation) are the
check of the separation memory (`tunnel.aero.dynamic_stall`) on its own: the section's table,
its time constants and nothing three-dimensional.  `pitch_loop` runs that experiment through
the product itself, the one step loop (`tunnel.rigs.march`) of every rig, on a wing that is
2-D to the accuracy the check needs: a straight rectangular wing of `SPAN_CHORDS` chords with
one panel per half and the whole shed wake kept, pitching about its quarter chord.  Each
panel is then a strip of 500 chords whose shed wake gives Theodorsen's circulatory lag
(tests/rigs/test_section_loop.py: within 2 % and 2 deg up to k = 0.2 at the default step)
and whose trailing vortices, 500 chords away, take 0.014 deg of induced angle per unit cl off
it (cl / (2 pi AR) at the root panel's control point).  What the lifting line has and a 2-D
tunnel's section has not is nothing else; what the section has and the lifting line has
not is the apparent-mass (non-circulatory) lift, pi k A cos(omega t) for a pitch of
amplitude A about the quarter chord (Theodorsen, NACA Report 496): the loop area it adds,
pi^2 k A^2, is reported beside the computed loops (docs/notes/memory2d.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["SPAN_CHORDS", "CHORDS_PER_STEP", "SectionLoop", "two_d_specimen", "pitch_loop"]

#: Span of the 2-D-limit wing, in chords (one panel per half).
SPAN_CHORDS = 1000.0
#: Largest distance travelled per step, in chords (the whole wake is kept; at 0.25 the
#: Theodorsen check holds within 2 % and 2 deg to k = 0.2, tests/rigs/test_section_loop.py).
CHORDS_PER_STEP = 0.25


@dataclass(frozen=True)
class SectionLoop:
    """The cycles of a section's pitch loop (`pitch_loop`), whole cycles in time order.

    time : (m,) chords travelled since the start, s = V t / c
    alpha_deg : (m,) the geometric angle of attack (the pitch attitude) [deg]
    cl : (m,) the section's lift coefficient (the 2-D-limit wing's CL)
    alpha_eff_deg : (m,) the panel's effective angle, the input of the memory [deg]
    separation : (m,) the panel's separation point f (NaN without memory)
    steps_per_cycle, cycles : the samples of one cycle, and the cycles returned
    converged : every step of the run converged
    """

    time: np.ndarray
    alpha_deg: np.ndarray
    cl: np.ndarray
    alpha_eff_deg: np.ndarray
    separation: np.ndarray
    steps_per_cycle: int
    cycles: int
    converged: bool

    def cycle(self, i: int = -1) -> tuple[np.ndarray, np.ndarray]:
        """(alpha_deg, cl) of cycle ``i`` of those returned (default the last)."""
        m = self.steps_per_cycle
        k = range(self.cycles)[i]
        return self.alpha_deg[k * m : (k + 1) * m], self.cl[k * m : (k + 1) * m]


def two_d_specimen(section, memory=None):
    """The 2-D-limit wing of ``section`` (a `tunnel.sections.tables.Section`): rectangular,
    `SPAN_CHORDS` chords of 1 m, one panel per half, moment centre (and so the pitch axis) at
    the quarter chord, units m-kg-s.  ``memory``: the section's time constants
    (`tunnel.specimen.SectionMemory`, semichords), or None for the defaults."""
    from tunnel.specimen import Specimen, Surface

    surf = Surface(
        "section",
        "mirrored",
        np.zeros(3),
        SPAN_CHORDS,
        0.0,
        0.0,
        0.0,
        np.array([0.0, 1.0]),
        np.ones(2),
        (section.name, section.name),
    )
    return Specimen(
        f"2-D limit of {section.name}",
        "m-kg-s",
        SPAN_CHORDS,
        SPAN_CHORDS,
        1.0,
        np.zeros(3),
        (surf,),
        {section.name: section},
        section_memory={} if memory is None else {section.name: memory},
    )


def pitch_loop(
    section,
    mean_deg: float,
    amplitude_deg: float,
    reduced_frequency: float,
    *,
    memory=None,
    separation: str = "memory",
    stall_model: str = "paper",
    cycles: int = 3,
    keep_cycles: int = 1,
    chords_per_step: float = CHORDS_PER_STEP,
) -> SectionLoop:
    """The section pitching as alpha = mean + A sin(omega t) about its quarter chord.

    Parameters
    ----------
    section : tunnel.sections.tables.Section
        The section's table.
    mean_deg, amplitude_deg : float
        The motion [deg].
    reduced_frequency : float
        k = omega c / (2 V), > 0.
    memory : tunnel.specimen.SectionMemory, optional
        The section's time constants [semichords]; None: the defaults.
    separation, stall_model : str
        `tunnel.aero.options.SolverOptions` choices (default: the memory, the paper model).
    cycles, keep_cycles : int
        Cycles run from the steady solution at the mean angle, and the last ones returned.
    chords_per_step : float
        The largest distance travelled per step [chords]; the steps per cycle are the
        smallest whole number that keeps to it (a cycle is pi / k chords).

    Returns
    -------
    SectionLoop
        The last ``keep_cycles`` cycles (the vortex core is 0, the whole wake kept, V = 1,
        rho = 1, c = 1).
    """
    from tunnel.aero.model import build_model
    from tunnel.aero.options import SolverOptions
    from tunnel.rigs.march import Prescribed, march
    from tunnel.rigs.motions import PitchOscillation

    if not (reduced_frequency > 0 and math.isfinite(reduced_frequency)):
        raise ValueError(f"reduced_frequency: must be a finite number > 0 (got {reduced_frequency!r})")
    if not (isinstance(cycles, int) and isinstance(keep_cycles, int) and 1 <= keep_cycles < cycles):
        raise ValueError(
            f"cycles, keep_cycles: whole numbers with 1 <= keep_cycles < cycles (got {cycles}, {keep_cycles})"
        )
    if not chords_per_step > 0:
        raise ValueError(f"chords_per_step: must be > 0 (got {chords_per_step!r})")
    spec = two_d_specimen(section, memory)
    options = SolverOptions(core_radius=0.0, keep_whole_wake=True, separation=separation, stall_model=stall_model)
    model = build_model(spec, options, 1.0, 1.0)
    omega = 2.0 * reduced_frequency  # c = V = 1
    m = int(math.ceil(2.0 * math.pi / omega / chords_per_step))
    dt = 2.0 * math.pi / omega / m
    rig = PitchOscillation(np.array([math.radians(mean_deg)]), math.radians(amplitude_deg), omega, 1.0)
    hist = march(Prescribed(model, rig, dt, 1.0), np.arange(cycles * m + 1) * dt)
    keep = slice((cycles - keep_cycles) * m, cycles * m)
    t = np.asarray(hist.time[keep])
    f = hist.separation
    return SectionLoop(
        time=t,
        alpha_deg=mean_deg + amplitude_deg * np.sin(omega * t),
        cl=np.asarray(hist.coefficients["CL"][keep, 0]),
        alpha_eff_deg=np.degrees(hist.alpha_eff[keep, 0, 0]),
        separation=np.full(t.size, np.nan) if f is None else np.asarray(f[keep, 0, 0]),
        steps_per_cycle=m,
        cycles=keep_cycles,
        converged=bool(np.all(hist.converged)),
    )
