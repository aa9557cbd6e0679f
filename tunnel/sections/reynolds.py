"""Reynolds-number-indexed sections: one section given by tables at several Reynolds numbers,
and each panel's table at its own Reynolds number."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from tunnel.sections.tables import Section


@dataclass(frozen=True, eq=False)
class ReynoldsSection:
    """One section given by several tables, each at its chord Reynolds number.

    Parameters
    ----------
    name : str
    reynolds : sequence of float
        Strictly increasing, > 0.
    tables : sequence of Section
        One per Reynolds number, all on the same alpha knots.
    labels : sequence of str
        Where each table comes from (its file), for the output record.
    roughness : str
        The surface condition all the tables are for (``"smooth"``, ``"standard"``, ...).

    Notes
    -----
    `at` interpolates each coefficient at each knot linearly in ln(Re) between the two
    neighbouring tables: exactly the table at a tabulated Re (the table itself is returned),
    and between two tables every value moves monotonically from one to the other.  Outside
    the tabulated range the nearest table is used (no extrapolation) and the label says so.
    """

    name: str
    reynolds: tuple
    tables: tuple
    labels: tuple
    roughness: str = "smooth"

    def __post_init__(self) -> None:
        re = tuple(float(r) for r in self.reynolds)
        object.__setattr__(self, "reynolds", re)
        object.__setattr__(self, "tables", tuple(self.tables))
        object.__setattr__(self, "labels", tuple(self.labels))
        if not re:
            raise ValueError("tables: at least one table")
        if len(self.tables) != len(re) or len(self.labels) != len(re):
            raise ValueError("tables: one table and one label per Reynolds number")
        if not all(r > 0 and math.isfinite(r) for r in re):
            raise ValueError("reynolds: must be finite and > 0")
        if any(b <= a for a, b in zip(re, re[1:])):
            raise ValueError("reynolds: must increase strictly from table to table")
        for i, t in enumerate(self.tables[1:], start=1):
            if not np.array_equal(t.alpha, self.tables[0].alpha):
                raise ValueError(
                    f"tables[{i}]: alpha knots differ from those of tables[0]; the tables "
                    "of one section must share their angles"
                )

    def at(self, reynolds: float) -> tuple[Section, str]:
        """The section at ``reynolds`` and a label saying which tables made it."""
        re = self.reynolds
        r = float(reynolds)
        if not (r > 0 and math.isfinite(r)):
            raise ValueError(f"reynolds: must be finite and > 0 (got {r})")
        if r <= re[0] or r >= re[-1]:
            k = 0 if r <= re[0] else len(re) - 1
            exact = r == re[k]
            note = "" if exact else f" (Re {r:.4g} outside the tables' {re[0]:.4g}..{re[-1]:.4g}: nearest used)"
            return self.tables[k], self.labels[k] + note
        for k in range(len(re)):
            if r == re[k]:
                return self.tables[k], self.labels[k]
        k = int(np.searchsorted(re, r)) - 1
        w = (math.log(r) - math.log(re[k])) / (math.log(re[k + 1]) - math.log(re[k]))
        a, b = self.tables[k], self.tables[k + 1]
        mix = {key: (1.0 - w) * getattr(a, key) + w * getattr(b, key) for key in ("cl", "cd", "cm")}
        label = f"{self.labels[k]} x {1.0 - w:.4f} + {self.labels[k + 1]} x {w:.4f} (ln Re)"
        s = Section(
            name=f"{self.name}@Re={r:.6g}",
            alpha=a.alpha,
            **mix,
            source=f"interpolated in ln(Re) at Re {r:.6g}: {label}",
        )
        return s, label


def panel_sections(
    sections: dict,
    names: Sequence[str],
    index: np.ndarray,
    chord: np.ndarray,
    velocity: float,
    kinematic_viscosity: float,
):
    """Per-panel sections when some are Reynolds-indexed; None when none is (nothing changes).

    Each panel of a `ReynoldsSection` takes it at its own ``Re = velocity chord / nu``.
    Returns ``(section_list, new_index, new_names, reynolds, labels)``: the sections in
    the order of ``new_index`` (one per distinct name and Re), and per panel its Re and
    the table label.
    """
    if not any(isinstance(sections[n], ReynoldsSection) for n in names):
        return None
    out, keys, new_index = [], {}, np.empty(len(index), dtype=np.int64)
    reynolds = np.empty(len(index))
    labels = []
    for i, (k, c) in enumerate(zip(index, chord)):
        name = names[int(k)]
        sec = sections[name]
        re = float(velocity) * float(c) / float(kinematic_viscosity)
        reynolds[i] = re
        if isinstance(sec, ReynoldsSection):
            key = (name, re)
            if key not in keys:
                s, label = sec.at(re)
                keys[key] = (len(out), label)
                out.append(s)
            j, label = keys[key]
        else:
            key = (name, None)
            if key not in keys:
                keys[key] = (len(out), name)
                out.append(sec)
            j, label = keys[key]
        new_index[i] = j
        labels.append(label)
    new_names = tuple(s.name for s in out)
    return out, new_index, new_names, reynolds, labels
