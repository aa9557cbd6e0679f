"""The campaign's ``index.html``: every run with its HDF5 and PNG links, damping overlays
across specimens, and comparisons with tunnel data (figure and RMS table per ``[[compare]]``).

The page and its figures are one output transaction (`tunnel.io.transaction`).  The
figures are drawn by `tunnel.plots.comparison` (`plot_damping_overlay`: the damping
parameter of each rig kind, `tunnel.results.plot_data.DAMPING_COLUMN`; `plot_compare`).
"""

from __future__ import annotations

import html
import os
import time
from pathlib import Path
from typing import Any

import tunnel
from tunnel.campaign.plan import Campaign, Task, TaskResult, plan, task_outputs
from tunnel.results.plot_data import DAMPING_COLUMN

__all__ = ["write_index"]


def _rel(path, base: Path) -> str:
    return Path(os.path.relpath(path, base)).as_posix()


def _save(fig, txn, out_dir: Path, name: str) -> Path:
    """Stage a figure of the index (drawn by `tunnel.plots`) in its transaction; returns its
    final path."""
    fig.savefig(txn.stage(name), dpi=100)
    return out_dir / name


def write_index(campaign: Campaign, results: list[TaskResult], out_dir=None, warnings: list[str] | None = None) -> Path:
    """Write ``<out_dir>/index.html``: every run with its HDF5 and PNG links, damping
    overlays across specimens (one figure per oscillation run and grid point), and
    comparisons with tunnel data (figure and RMS table per ``[[compare]]`` match).

    A ``[[compare]]`` data file that is missing or does not match the run is a
    warning in the page (and appended to ``warnings``), not an error.
    """
    from tunnel.io.transaction import Transaction

    out_dir = Path(out_dir) if out_dir is not None else campaign.out
    out_dir.mkdir(parents=True, exist_ok=True)
    with Transaction(out_dir / "index.html") as txn:  # the page and its figures replaced together
        return _write_index(campaign, results, out_dir, warnings, txn)


def _write_index(campaign, results, out_dir: Path, warnings, txn) -> Path:
    from tunnel.io.hdf5 import read_run
    from tunnel.io.tables import read_tunnel_csv
    from tunnel.plots.comparison import plot_compare, plot_damping_overlay
    from tunnel.results.comparison import compare, format_compare_table

    warns = warnings if warnings is not None else []
    tasks = {t.name: t for t in plan(campaign, out_dir)}
    by_name = {r.name: r for r in results}
    runs: dict[str, Any] = {}

    def load(name):
        if name not in runs:
            r = by_name.get(name)
            t = tasks.get(name)
            runs[name] = None
            if r is not None and t is not None and r.status in ("ok", "skipped") and Path(t.out).is_file():
                try:
                    runs[name] = read_run(t.out)
                except (OSError, ValueError, KeyError) as exc:
                    warns.append(f"{t.out}: cannot read ({exc})")
        return runs[name]

    # damping overlays: group tasks by run label and grid point, curves across specimens
    overlays = []
    groups: dict[str, list[Task]] = {}
    for t in tasks.values():
        if t.kind in DAMPING_COLUMN:
            groups.setdefault(t.name[len(t.specimen_stem) + 1 :], []).append(t)
    for key, members in groups.items():
        runs_ = [(run.specimen_name or t.specimen_stem, run) for t in members if (run := load(t.name)) is not None]
        fig = plot_damping_overlay(runs_, members[0].kind, title=f"{key}: damping across specimens")
        if fig is None:
            continue
        overlays.append((key, _save(fig, txn, out_dir, f"overlay-{key}-damping.png")))

    # comparisons with tunnel data
    comparisons = []
    for i, c in enumerate(campaign.compare):
        matches = [t for t in tasks.values() if (c.specimen in ("*", t.specimen_stem)) and (c.run in ("*", t.label))]
        if not c.data.is_file():
            warns.append(f"compare[{i}]: tunnel data {c.data} not found; comparison skipped")
            continue
        try:
            data = read_tunnel_csv(c.data)
        except (OSError, ValueError) as exc:
            warns.append(f"compare[{i}]: {exc}")
            continue
        if not matches:
            warns.append(f"compare[{i}]: no run matches specimen {c.specimen!r}, run {c.run!r}")
        for t in matches:
            run = load(t.name)
            if run is None:
                warns.append(f"compare[{i}]: {t.name} has no result; comparison with {c.data.name} skipped")
                continue
            try:
                res = compare(run, data)
            except ValueError as exc:
                warns.append(f"compare[{i}]: {t.name} vs {c.data.name}: {exc}")
                continue
            fig = plot_compare(run, data, res)
            png = _save(fig, txn, out_dir, f"{t.name}-vs-{c.data.stem}.png")
            comparisons.append((t.name, c.data, format_compare_table(res), png))

    # the page
    e = html.escape
    css = (
        "body{font-family:sans-serif;margin:2em;max-width:1200px}table{border-collapse:collapse}"
        "td,th{border:1px solid #ccc;padding:3px 8px;text-align:left}.failed{color:#b00}"
        ".ok{color:#070}.skipped{color:#555}img.thumb{height:120px;margin:2px}.warn{color:#a60}"
    )
    parts = [
        f"<!doctype html><html><head><meta charset='utf-8'><title>{e(campaign.name)}</title>"
        f"<style>{css}</style></head><body><h1>{e(campaign.name)}</h1>",
        f"<p>Campaign file <code>{e(str(campaign.path))}</code>; tunnel {e(tunnel.__version__)}; "
        f"written {e(time.strftime('%Y-%m-%d %H:%M:%S'))}.</p>",
    ]
    n_bad = sum(r.status == "failed" for r in results)
    parts.append(
        f"<p>{len(results)} run(s): {sum(r.status == 'ok' for r in results)} run, "
        f"{sum(r.status == 'skipped' for r in results)} kept, {n_bad} failed.</p>"
    )
    if warns:
        parts.append("<h2>Warnings</h2><ul>" + "".join(f"<li class='warn'>{e(w)}</li>" for w in warns) + "</ul>")
    parts.append(
        "<h2>Runs</h2><table><tr><th>run</th><th>status</th><th>seconds</th><th>message</th><th>files</th></tr>"
    )
    for r in results:
        t = tasks.get(r.name)
        links = []
        if t is not None and Path(t.out).is_file():
            links.append(f"<a href='{e(_rel(t.out, out_dir))}'>{e(Path(t.out).name)}</a><br>")
            for f in task_outputs(t)[1:]:
                rel = e(_rel(f, out_dir))
                links.append(f"<a href='{rel}'><img class='thumb' src='{rel}' title='{e(Path(f).name)}'></a>")
        parts.append(
            f"<tr><td>{e(r.name)}</td><td class='{r.status}'>{e(r.status)}</td>"
            f"<td>{r.seconds:.1f}</td><td>{e(r.message)}</td><td>{''.join(links)}</td></tr>"
        )
    parts.append("</table>")
    if overlays:
        parts.append("<h2>Damping across specimens</h2>")
        for key, png in overlays:
            parts.append(f"<h3>{e(key)}</h3><img src='{e(_rel(png, out_dir))}'>")
    if comparisons:
        parts.append("<h2>Comparison with tunnel data</h2>")
        for name, data, rows, png in comparisons:
            parts.append(
                f"<h3>{e(name)} vs {e(data.name)}</h3><table><tr>"
                + "".join(f"<th>{e(h)}</th>" for h in _COMPARE_HEADER())
                + "</tr>"
            )
            for row in rows:
                parts.append("<tr>" + "".join(f"<td>{e(str(x))}</td>" for x in row) + "</tr>")
            parts.append(f"</table><p><img src='{e(_rel(png, out_dir))}'></p>")
    parts.append("</body></html>\n")
    txn.stage("index.html").write_text("\n".join(parts), encoding="utf-8")
    return txn.commit()[-1]


def _COMPARE_HEADER():
    from tunnel.results.comparison import COMPARE_TABLE_COLUMNS

    return COMPARE_TABLE_COLUMNS
