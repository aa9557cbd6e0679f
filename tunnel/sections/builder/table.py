"""`SectionTable`: a generated section table on the 1-deg grid -180..180 deg."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tunnel.sections.files import TABLE_COLUMNS

__all__ = ["SectionTable"]


@dataclass(frozen=True, slots=True)
class SectionTable:
    """A generated section table on the 1-deg grid -180..180.

    Attributes
    ----------
    alpha_deg, cl, cd, cm : ndarray, shape (361,)
        Angle [deg] and coefficients (cm about the quarter chord, nose up +).
    header_lines : tuple of str
        The CSV comment lines: source, method, every input value with its
        source, derived values.
    inputs : dict
        Every input value after defaults were resolved (degrees for angles).
    ranges : tuple of (float, float, str)
        The table's pieces: (from, to [deg], what and where from), for the figure.
    """

    alpha_deg: np.ndarray
    cl: np.ndarray
    cd: np.ndarray
    cm: np.ndarray
    header_lines: tuple[str, ...]
    inputs: dict
    ranges: tuple = ()

    def __getitem__(self, key: str) -> np.ndarray:
        if key not in TABLE_COLUMNS:
            raise KeyError(key)
        return getattr(self, key)

    def to_frame(self):
        """The table as a pandas DataFrame (columns alpha_deg, cl, cd, cm)."""
        import pandas as pd

        return pd.DataFrame({k: getattr(self, k) for k in TABLE_COLUMNS})
