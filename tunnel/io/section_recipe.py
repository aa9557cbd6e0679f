"""Recipe files (``tunnel sections build RECIPE.toml``): read a recipe, check it, build its table
by the method it names (summary values, a polar CSV, an airfoil through NeuralFoil; the
builders are `tunnel.sections.builder`)."""

from __future__ import annotations

import numpy as np

from tunnel.sections.builder.airfoil import build_from_airfoil
from tunnel.sections.builder.polar import build_from_polar
from tunnel.sections.builder.summary import build_section_table
from tunnel.sections.builder.table import SectionTable

__all__ = ["read_polar_csv", "build_from_recipe"]

_SUMMARY_KEYS = (
    "alpha_l0",
    "cl_alpha",
    "alpha_linear_end",
    "alpha_cl_max",
    "cl_max",
    "cm_ac",
    "cd_min",
    "stall_drop_deg",
    "cl_after_drop",
    "cd_stall",
    "cd_after_drop",
    "alpha_linear_start",
    "alpha_cl_min",
    "cl_min",
    "stall_drop_deg_neg",
    "cl_after_drop_neg",
)
_SUMMARY_REQUIRED = _SUMMARY_KEYS[:8]
_AIRFOIL_KEYS = (
    "airfoil",
    "reynolds",
    "n_crit",
    "xtr_upper",
    "xtr_lower",
    "model_size",
    "cl_max",
    "alpha_cl_max",
    "cl_min",
    "alpha_cl_min",
    "reference_cl_max",
    "post_stall_deg",
)
_TOP_KEYS = ("title", "method", "output", "aspect_ratio", "blend_deg", "notes", "inputs", "sources")


def read_polar_csv(path) -> dict:
    """A polar CSV: ``#`` comment lines, a header naming ``alpha_deg, cl, cd, cm`` (cm optional,
    zero), one row per angle.  Returns the columns and the comment lines."""
    from pathlib import Path

    from tunnel.sections.textfile import read_input

    try:  # bounded: not a device, a FIFO, a directory or a file over 64 MiB
        text = read_input(Path(path)).decode("utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(f"cannot read polar: {getattr(exc, 'strerror', None) or type(exc).__name__}") from None
    comments, header, rows = [], None, []
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            comments.append(line[1:].strip())
            continue
        cells = [c.strip() for c in line.split(",")]
        if header is None:
            header = cells
            for col in ("alpha_deg", "cl", "cd"):
                if col not in header:
                    raise ValueError(f"polar: missing column {col!r} (header line {lineno}: {line!r})")
            unknown = set(header) - {"alpha_deg", "cl", "cd", "cm"}
            if unknown:
                raise ValueError(f"polar: line {lineno}: unknown column(s) {', '.join(sorted(unknown))}")
            continue
        if len(cells) != len(header):
            raise ValueError(f"polar: line {lineno}: {len(cells)} values for {len(header)} columns")
        try:
            rows.append([float(c) for c in cells])
        except ValueError:
            raise ValueError(f"polar: line {lineno}: a value is not a number ({line!r})") from None
    if header is None or not rows:
        raise ValueError("polar: no header line or no data rows")
    data = np.array(rows)
    out = {col: data[:, i] for i, col in enumerate(header)}
    out.setdefault("cm", np.zeros(len(rows)))
    out["comments"] = comments
    return out


def build_from_recipe(path) -> tuple[SectionTable, object]:
    """Read a recipe TOML and build its table; returns (table, output CSV path).

    The recipe: ``method`` = ``"summary"`` | ``"polar"`` | ``"airfoil"``; ``[inputs]`` the
    method's inputs (`build_section_table`'s keywords; ``file`` of a polar CSV; `build_from_airfoil`'s
    ``airfoil``, ``reynolds`` and options); ``[sources]`` input name -> where it comes from (for a
    polar: ``file``); optional ``title``, ``output`` (CSV path relative to the recipe; default the
    recipe's name with ``.csv``), ``aspect_ratio``, ``blend_deg``, ``notes`` (list of lines).

    Raises
    ------
    tunnel.io.toml.InputError
        One line naming the file and the key.
    """
    import tomllib
    from pathlib import Path

    from tunnel.io.toml import InputError
    from tunnel.sections.textfile import read_input

    file = str(path)
    p = Path(path)
    try:  # bounded, as every input (`tunnel.sections.textfile.read_input`)
        data = tomllib.loads(read_input(p).decode("utf-8"))
    except OSError as exc:
        raise InputError(file, "", f"cannot read: {exc.strerror or type(exc).__name__}") from None
    except UnicodeDecodeError:
        raise InputError(file, "", "not a UTF-8 text file") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(file, "", f"TOML syntax error: {exc}") from None
    for k in data:
        if k not in _TOP_KEYS:
            raise InputError(file, k, f"unknown key (known: {', '.join(_TOP_KEYS)})")
    method = data.get("method")
    if method not in ("summary", "polar", "airfoil"):
        raise InputError(file, "method", f"expected 'summary', 'polar' or 'airfoil' (got {method!r})")
    inputs = data.get("inputs", {})
    sources = data.get("sources", {})
    for key, v in (("inputs", inputs), ("sources", sources)):
        if not isinstance(v, dict):
            raise InputError(file, key, "expected a table")
    for k, v in sources.items():
        if not isinstance(v, str):
            raise InputError(file, f"sources.{k}", f"expected a string (got {type(v).__name__})")
    notes = data.get("notes", [])
    if not (isinstance(notes, list) and all(isinstance(n, str) for n in notes)):
        raise InputError(file, "notes", "expected an array of strings")
    notes = [n if n.startswith("note:") else f"note: {n}" for n in notes]
    common = {}
    for k in ("aspect_ratio", "blend_deg"):
        if k in data:
            if isinstance(data[k], bool) or not isinstance(data[k], (int, float)):
                raise InputError(file, k, f"expected a number (got {data[k]!r})")
            common[k] = float(data[k])
    title = data.get("title")
    if title is not None and not isinstance(title, str):
        raise InputError(file, "title", "expected a string")
    out = p.parent / data["output"] if "output" in data else p.with_suffix(".csv")

    def number(k):
        v = inputs[k]
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise InputError(file, f"inputs.{k}", f"expected a number (got {v!r})")
        return float(v)

    try:
        if method == "summary":
            for k in inputs:
                if k not in _SUMMARY_KEYS:
                    raise InputError(file, f"inputs.{k}", f"unknown input (known: {', '.join(_SUMMARY_KEYS)})")
            for k in _SUMMARY_REQUIRED:
                if k not in inputs:
                    raise InputError(file, f"inputs.{k}", "missing key")
            kw = {k: number(k) for k in inputs}
            if "blend_deg" in common:
                raise InputError(file, "blend_deg", "only for the 'polar' and 'airfoil' methods")
            table = build_section_table(
                **kw, **common, sources=sources, notes=notes, **({"title": title} if title else {})
            )
        elif method == "polar":
            if set(inputs) != {"file"} or not isinstance(inputs.get("file"), str):
                raise InputError(file, "inputs.file", "expected one key 'file', the polar CSV's path")
            src = sources.pop("file", None)
            if not src:
                raise InputError(file, "sources.file", "missing: say where the polar comes from")
            try:
                polar = read_polar_csv(p.parent / inputs["file"])
            except ValueError as exc:
                raise InputError(file, "inputs.file", f"{inputs['file']}: {exc}") from None
            table = build_from_polar(
                polar["alpha_deg"],
                polar["cl"],
                polar["cd"],
                polar["cm"],
                **common,
                title=title or f"section table built from the polar {inputs['file']}",
                polar_source=f"{inputs['file']}: {src}",
                sources=sources,
                notes=[*(f"polar file comment: {c}" for c in polar["comments"]), *notes],
            )
        else:
            for k in inputs:
                if k not in _AIRFOIL_KEYS:
                    raise InputError(file, f"inputs.{k}", f"unknown input (known: {', '.join(_AIRFOIL_KEYS)})")
            for k in ("airfoil", "reynolds"):
                if k not in inputs:
                    raise InputError(file, f"inputs.{k}", "missing key")
            kw = {k: (inputs[k] if k in ("airfoil", "model_size") else number(k)) for k in inputs}
            for k in ("airfoil", "model_size"):
                if k in kw and not isinstance(kw[k], str):
                    raise InputError(file, f"inputs.{k}", "expected a string")
            airfoil = kw.pop("airfoil")
            reynolds = kw.pop("reynolds")
            table = build_from_airfoil(airfoil, reynolds, **kw, **common, title=title, sources=sources, notes=notes)
    except InputError:
        raise
    except ValueError as exc:
        msg = str(exc)
        key = msg.split(":", 1)[0] if ":" in msg else ""
        where = (
            f"inputs.{key}" if key in inputs else (key if key in ("sources", "aspect_ratio", "blend_deg") else "inputs")
        )
        raise InputError(file, where, msg) from None
    return table, out
