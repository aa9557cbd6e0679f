"""Run the commands of docs/tutorial.md and make its figures (docs/figures/tutorial-*.png).

The tutorial is the single source: this script reads docs/tutorial.md, writes every file
it shows (a code block preceded by ``<!-- file: NAME -->``), runs every command of its
``bash`` blocks in order (``pip`` lines are skipped: the package is installed already) and
copies the figures the tutorial shows into docs/figures.  tests/cli/test_tutorial.py runs the
same commands in a cheap form (`cheap`: fewer angles, shorter oscillations), so that the
tutorial cannot drift from the program.

    python docs/scripts/tutorial.py [WORKDIR]     # default: a temporary directory
"""

from __future__ import annotations

import re
import shlex
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

DOCS = Path(__file__).resolve().parents[1]
TUTORIAL = DOCS / "tutorial.md"

#: Figure of the work directory -> the name it has in docs/figures.
FIGURES = {
    "sections/naca2412.png": "tutorial-section.png",
    "my_wing.png": "tutorial-show.png",
    "reports/my_wing-static-coefficients.png": "tutorial-static.png",
    "reports/my_wing-roll-osc-damping.png": "tutorial-roll-damping.png",
    "reports/my_wing-roll-osc-loops.png": "tutorial-roll-loops.png",
}

#: The cheap form of the tutorial's long options (tests/cli/test_tutorial.py).
CHEAP = {
    "--alpha -4:24:2": "--alpha 0,8",
    "--alpha 0:24:4": "--alpha 0,12 --cycles 2 --steps-per-cycle 16",
}


def steps(text: str | None = None) -> list[tuple[str, str, str]]:
    """The tutorial's steps in order: ("file", name, content) and ("run", command, "")."""
    text = TUTORIAL.read_text(encoding="utf-8") if text is None else text
    out = []
    for m in re.finditer(r"(<!-- file: (\S+) -->\s*\n)?```(\w*)\n(.*?)```", text, re.S):
        name, lang, body = m.group(2), m.group(3), m.group(4)
        if name:
            out.append(("file", name, body))
        elif lang == "bash":
            for line in body.splitlines():
                line = line.split(" #")[0].strip()
                if line and not line.startswith(("#", "pip ")):
                    out.append(("run", line, ""))
    return out


def cheap(command: str) -> str:
    for long, short in CHEAP.items():
        command = command.replace(long, short)
    return command


def argv(command: str) -> list[str]:
    """A tutorial command as the argument list that runs it with this interpreter."""
    args = shlex.split(command)
    if args[0] == "tunnel":
        return [sys.executable, "-m", "tunnel", *args[1:]]
    if args[0] == "python":
        return [sys.executable, *args[1:]]
    raise ValueError(f"tutorial: unexpected command {command!r}")


def _subprocess(command: str, workdir: Path, echo: bool) -> str:
    res = subprocess.run(argv(command), cwd=workdir, capture_output=True, text=True)
    if echo:
        print(res.stdout, end="")
        print(res.stderr, end="", file=sys.stderr)
    if res.returncode != 0:
        raise RuntimeError(f"tutorial: {command!r} exited {res.returncode}: {res.stderr.strip()[-500:]}")
    return res.stdout


def run(workdir: Path, *, fast: bool = False, echo: bool = True, execute=_subprocess) -> dict[str, str]:
    """Write the tutorial's files into ``workdir`` and run its commands there (``fast``: the
    cheap form) with ``execute(command, workdir, echo)``, by default one process per command.
    Returns each command's standard output (as the tutorial writes the command; what
    ``execute`` returned, None for an ``execute`` that returns nothing).  Raises RuntimeError
    naming the command that failed."""
    workdir.mkdir(parents=True, exist_ok=True)
    printed = {}
    for kind, what, body in steps():
        if kind == "file":
            path = workdir / what
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(body, encoding="utf-8")
            continue
        command = cheap(what) if fast else what
        if echo:
            print(f"$ {command}", flush=True)
        printed[what] = execute(command, workdir, echo)
    return printed


def shown_tables(text: str | None = None) -> list[tuple[str, list[str]]]:
    """The abridged summary tables the tutorial shows, each after the command that prints it:
    (command, rows), a row's columns left out written `...` (a text block whose first line
    starts with ``alpha``, after the last command before it)."""
    text = TUTORIAL.read_text(encoding="utf-8") if text is None else text
    out, command = [], None
    for m in re.finditer(r"```(\w*)\n(.*?)```", text, re.S):
        lang, body = m.group(1), m.group(2)
        if lang == "bash":
            runs = [line.split(" #")[0].strip() for line in body.splitlines()]
            runs = [line for line in runs if line.startswith("tunnel ")]
            command = runs[-1] if runs else command
        elif not lang and body.startswith("alpha") and command is not None:
            out.append((command, body.splitlines()[1:]))
    return out


def table_drift(printed: dict[str, str], text: str | None = None) -> list[str]:
    """The rows of the tutorial's tables (`shown_tables`) that the program did not print: each
    row's columns before the `...` must begin the printed row of its angle, and those after
    it end that row (compared by words)."""
    drift = []
    for command, rows in shown_tables(text):
        lines = [line.split() for line in (printed.get(command) or "").splitlines()]
        for row in rows:
            head, _, tail = (part.split() for part in row.partition("..."))
            match = [w for w in lines if w[: len(head)] == head]
            if not match or (tail and match[0][-len(tail) :] != tail):
                got = " ".join(match[0]) if match else "no such row"
                drift.append(f"{command}: the tutorial shows {row.strip()!r}, the program printed {got!r}")
    return drift


def main(argv_: list[str]) -> int:
    work = Path(argv_[1]) if len(argv_) > 1 else Path(tempfile.mkdtemp(prefix="tunnel-tutorial-"))
    printed = run(work)
    drift = table_drift(printed)
    for line in drift:
        print(f"tutorial: {line}", file=sys.stderr)
    (DOCS / "figures").mkdir(exist_ok=True)
    for src, dst in FIGURES.items():
        shutil.copyfile(work / src, DOCS / "figures" / dst)
        print(f"copied {work / src} -> docs/figures/{dst}")
    return 1 if drift else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
