"""A fuzz of the AVL reader over files built from AVL's keyword grammar (hypothesis).

Each example is a valid AVL file drawn from the grammar (docs/theory.md section 11): a header
with trailing words, separators and an optional CDp; one to three SURFACEs with their keywords in
any order (COMPONENT or INDEX, YDUPLICATE, SCALE, TRANSLATE, ANGLE, NOALBE, NOLOAD, CDCL), 2-4
SECTIONs with or without Nspan and Sspace (every Sspace kind), NACA, CLAF, CDCL, CONTROL lines of
0-6 numbers and DESIGN lines with or without a weight; keywords long, short or lower-case,
comment lines, blank lines, '!' comments, unknown keywords.  Properties: the import exits 0
(or, if it refuses, 2 with one line and nothing written), the specimen loads, and where optvl
(AVL itself) is installed AVL's reading of the file is the import's, AVL's strip count its panel
count, a file AVL stops on is a file the import refuses, and a file AVL reads is one the import
writes unless it has no strips or two surfaces on top of each other (which AVL takes as two
coincident vortex sheets).

The number of examples is CI-cheap by default (8 with optvl, 25 without); the environment variable
TUNNEL_AVL_FUZZ_EXAMPLES asks for more (``TUNNEL_AVL_FUZZ_EXAMPLES=500 python -m pytest -q
tests/io/test_avl_fuzz.py -n 0``).
"""

from __future__ import annotations

import contextlib
import io
import os

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests.avl_oracle import avl, compare_reading, have_optvl
from tunnel.io.avl import parse_avl
from tunnel.io.toml import load_specimen

EXAMPLES = int(os.environ.get("TUNNEL_AVL_FUZZ_EXAMPLES", "8" if have_optvl() else "25"))

num = st.floats(min_value=-5.0, max_value=5.0, allow_nan=False, allow_infinity=False).map(lambda x: round(x, 4))
small = st.floats(min_value=-3.0, max_value=3.0, allow_nan=False).map(lambda x: round(x, 3))
positive = st.floats(min_value=0.3, max_value=3.0, allow_nan=False).map(lambda x: round(x, 3))
sspace = st.sampled_from([0.0, 1.0, -1.0, 2.0, -2.0, 3.0, -3.0, 0.5, 1.5, -1.5, 2.5, -2.5, 3.5])
trailing = st.sampled_from(["", "", "   words after the numbers", "  # hash words", " ! bang comment"])
bang = st.sampled_from(["", "", " ! a comment", "   !"])


def keyword(word: str):
    """A keyword as AVL matches it: its first four letters, any case, anything after them."""
    return st.sampled_from([word, word[:4], word.lower(), word[:4].lower() + "xyz", word.capitalize()])


def ld(values, draw) -> str:
    """A list-directed line: blanks, commas or tabs between the values, words after them."""
    sep = draw(st.sampled_from(["  ", ", ", "\t", " , "]))
    return sep.join(f"{v:g}" for v in values) + draw(trailing)


@st.composite
def section(draw, y: float, per_section: bool) -> list[list[str]]:
    blocks = [[draw(keyword("SECTION"))]]
    lines = blocks[0]
    vals = [draw(num), y, draw(small), draw(positive), draw(small)]
    if per_section or draw(st.booleans()):
        vals += [draw(st.sampled_from([0, 1, 2, 3, 4, 5, 6, 3, 4])), draw(sspace)]
    lines.append(" ".join(f"{v:g}" for v in vals) + draw(bang))
    for kw in draw(st.lists(st.sampled_from(["NACA", "CLAF", "CDCL", "CONTROL", "DESIGN"]), max_size=3)):
        lines = []
        blocks.append(lines)
        if kw == "NACA":
            lines += [draw(keyword("NACA")), draw(st.sampled_from(["0012", "2412", "4415", "12", "0009"]))]
        elif kw == "CLAF":
            lines += [draw(keyword("CLAF")), ld([draw(st.floats(0.5, 1.5).map(lambda x: round(x, 3)))], draw)]
        elif kw == "CDCL":
            lines += [draw(keyword("CDCL")), ld([-0.5, 0.012, 0.3, 0.008, 1.2, 0.02], draw)]
        elif kw == "CONTROL":
            n = draw(st.integers(0, 6))
            nums = [1.0, 0.75, 0.0, 1.0, 0.0, -1.0][:n]
            lines += [
                draw(keyword("CONTROL")),
                " ".join([draw(st.sampled_from(["flap", "ail", "elev"]))] + [f"{v:g}" for v in nums])
                + (draw(bang) if n in (0, 6) else ""),
            ]
        else:
            lines += [draw(keyword("DESIGN")), draw(st.sampled_from(["twist", "twist 0.5", "wash 1"]))]
    return blocks


@st.composite
def surface(draw, index: int, iysym: int) -> list[list[str]]:
    lines = [draw(keyword("SURFACE")), f"Surface {index}"]
    blocks = [lines]
    given = draw(st.sampled_from([2, 4, 4]))
    nspan = draw(st.integers(4, 16))
    lines.append(
        " ".join(f"{v:g}" for v in [draw(st.integers(1, 8)), draw(sspace), nspan, draw(sspace)][:given]) + draw(bang)
    )
    extras = draw(
        st.lists(
            st.sampled_from(["COMPONENT", "INDEX", "YDUPLICATE", "SCALE", "TRANSLATE", "ANGLE", "NOALBE", "NOLOAD"]),
            max_size=4,
            unique=True,
        )
    )
    ydup = iysym == 0 and "YDUPLICATE" in extras
    for kw in extras:
        lines = []
        blocks.append(lines)
        if kw in ("COMPONENT", "INDEX"):
            lines += [draw(keyword(kw)), str(draw(st.integers(1, 3)))]
        elif kw == "YDUPLICATE" and ydup:
            lines += [draw(keyword(kw)), ld([draw(st.sampled_from([0.0, 0.0, -1.0]))], draw)]
        elif kw == "SCALE":
            lines += [
                draw(keyword(kw)),
                ld([draw(positive), draw(positive), draw(st.sampled_from([1.0, 0.5, 0.0]))], draw),
            ]
        elif kw == "TRANSLATE":
            lines += [draw(keyword(kw)), ld([draw(small), draw(st.sampled_from([0.0, 0.0, 0.5])), draw(small)], draw)]
        elif kw == "ANGLE":
            lines += [draw(keyword(kw)), ld([draw(small)], draw)]
        elif kw in ("NOALBE", "NOLOAD"):
            lines.append(draw(keyword(kw)))
    n_sec = draw(st.integers(2, 4))
    ys = sorted({round(y, 3) for y in draw(st.lists(st.floats(0.0, 6.0), min_size=n_sec, max_size=n_sec))})
    if len(ys) < 2:
        ys = [0.0, 3.0]
    ys = [ys[0]] + [y for a, y in zip(ys, ys[1:]) if y - a > 0.2]
    if len(ys) < 2:
        ys = [ys[0], ys[0] + 2.0]
    for y in ys:
        blocks += draw(section(y, given == 2))
    return blocks


@st.composite
def avl_file(draw) -> str:
    iysym = draw(st.sampled_from([0, 0, 1]))
    head = [
        "Fuzz " + draw(st.sampled_from(["wing", "airplane ! with a comment"])),
        ld([draw(st.sampled_from([0.0, 0.1]))], draw),
        ld([iysym, 0, 0.0], draw),
        ld([draw(st.sampled_from([10.0, 0.0])), draw(positive), draw(positive) * 4], draw),
        ld([draw(small), 0.0, draw(small)], draw),
    ]
    if draw(st.booleans()):
        head.append(ld([draw(st.sampled_from([0.0, 0.012]))], draw))
    blocks = [[line] for line in head]
    for k in range(draw(st.integers(1, 3))):
        blocks += draw(surface(k + 1, iysym))
    out = []
    for b, block in enumerate(blocks):
        for i, line in enumerate(block):
            out.append(line)
            # lines AVL skips anywhere; an unknown keyword only where a keyword is expected
            between = i == len(block) - 1 and b >= len(head) - 1
            if draw(st.integers(0, 9)) == 0:
                out.append(
                    draw(st.sampled_from(["# a comment line", "! another", "", "   ", *(["END"] if between else [])]))
                )
    return "\n".join(out) + "\n"


@settings(
    max_examples=EXAMPLES,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow, HealthCheck.data_too_large],
)
@given(text=avl_file())
def test_fuzz_of_the_keyword_grammar(tmp_path_factory, text):
    from tunnel.cli.imports import run_import_avl

    work = tmp_path_factory.mktemp("fuzz")
    src = work / "f.avl"
    src.write_text(text, encoding="utf-8")
    out = io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(out):
        code = run_import_avl(src, work / "f.toml", None, None, airfoils="thin")
    lines = [line for line in out.getvalue().splitlines() if line.startswith("error:")]
    assert code in (0, 2), out.getvalue()
    if code == 2:
        assert len(lines) == 1 and "Traceback" not in out.getvalue(), out.getvalue()
        assert sorted(p.name for p in work.iterdir()) == ["f.avl"]
    else:
        spec = load_specimen(work / "f.toml")
        for surf in spec.surfaces:  # a control covers whole panels: AVL's intervals end on panel edges
            for c in surf.controls:
                assert set(np.unique(c.panel_weights(surf.stations))) <= {0.0, 1.0}, text
    if not have_optvl():
        return
    data = avl(src)
    if "failed" in data:
        assert code == 2, (text, data["output"][-1500:])  # what AVL stops on, the import refuses
        return
    geom = parse_avl(src)
    assert compare_reading(geom, data) == [], text
    if code == 0:
        from tunnel.aero.geometry import discretize

        strips = sum(data["strips_per_surface"]) * (2 if geom.iysym else 1)
        assert discretize(spec).n_panels == strips, text
    else:  # AVL read it: the import refuses only a file without strips, or surfaces on top of each other
        assert sum(data["strips_per_surface"]) == 0 or "the surfaces overlap" in lines[0], lines
