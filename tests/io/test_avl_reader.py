"""The AVL reader reads what AVL's reader reads (issue 32, items 1, 2, 3, 6 and 9, and the lexical rules).

Every case is written from the behaviour of AVL's own reader (``ainput.f`` INPUT and RDLINE,
``userio.f`` GETFLT, ``amake.f`` MAKESURF of AVL 3.32 and 3.40, as the project's reference notes
on AVL's reader set them out; docs/theory.md section 11) and, where optvl (AVL's Fortran with a
Python interface, the ``avl`` extra) is installed, checked against AVL itself: optvl reads the
same file and its values per surface and section (the header, SCALE, TRANSLATE, ANGLE, each
SECTION's numbers, Nspan and Sspace, CLAF, CONTROL and DESIGN data) and its strip counts must be
the import's (`tests.avl_oracle.compare_reading`; numbers to 1e-9, they are the file's own).
"""

from __future__ import annotations

import numpy as np
import pytest

from tests.avl_oracle import avl, compare_reading, have_optvl
from tunnel.io.avl import line_list, parse_avl
from tunnel.io.avl_mesh import surface_strips
from tunnel.io.toml import InputError

HEADER = "W\n0.0\n0 0 0.0\n10 1 10\n0.25 0 0\n"
WING = "SURFACE\nWing\n8 1.0 12 1.0\nYDUPLICATE\n0.0\nSECTION\n0 0 0 1 0\nSECTION\n0 5 0 1 0\n"


def read(tmp_path, text: str, name: str = "w.avl"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path, parse_avl(path)


def strips(geom) -> list[int]:
    """Strips per surface as AVL lays them (`tunnel.io.avl_mesh.surface_strips`), images excluded."""
    out = []
    for s in geom.surfaces:
        secs = [(c.yle, c.zle, c.nspan, c.sspace, c.line) for c in s.sections]
        out.append(sum(iv.count for iv in surface_strips(geom.path, s.line, s.name, s.nspan, s.sspace, secs)))
    return out


def agrees_with_avl(path, geom) -> None:
    """AVL's own reading of the file is the import's (when optvl is installed)."""
    if not have_optvl():
        return
    data = avl(path)
    assert "failed" not in data, data.get("output", "")[-2000:]
    assert compare_reading(geom, data) == []
    # AVL lists each YDUPLICATE image as a surface of its own, named '<name> (YDUP)'
    theirs = [n for n, name in zip(data["strips_per_surface"], data["surface_names"]) if not name.endswith("(YDUP)")]
    assert strips(geom) == theirs


def refused(tmp_path, text: str) -> str:
    path = tmp_path / "bad.avl"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(InputError) as info:
        parse_avl(path)
    line = str(info.value)
    assert "\n" not in line and line.startswith(f"{path}: ")
    return line


def refused_by_avl(path) -> None:
    """AVL refuses the file too: a read error, or it stops (when optvl is installed)."""
    if have_optvl():
        assert "failed" in avl(path)


# --------------------------------------------------------------------------- item 1: words after numbers


def test_words_after_the_numbers_of_a_list_directed_line(tmp_path):
    """Item 1, the issue's repro: AVL reads the header, YDUPLICATE, SCALE, TRANSLATE and ANGLE
    lines list-directed, exactly the values it needs, and ignores the rest of the line."""
    text = (
        "W\n0.0   Mach\n0 0 0.0   iYsym iZsym Zsym\n10 1 10  Sref Cref Bref reference area, chord, span\n"
        "0.25 0 0  Xref Yref Zref\n0.012 CDp # profile drag\nSURFACE\nWing\n8 1.0 12 0.0\nYDUPLICATE\n0.0 mirror\n"
        "SCALE\n1 1 1 no scaling\nTRANSLATE\n0 0 0 none\nANGLE\n1.0  twist angle bias for whole surface\n"
        "SECTION\n0 0 0 1 0\nSECTION\n0 5 0 1 0\n"
    )
    path, g = read(tmp_path, text)
    assert (g.mach, g.sref, g.cref, g.bref, g.cdp) == (0.0, 10.0, 1.0, 10.0, 0.012)
    assert g.surfaces[0].angle == 1.0 and g.surfaces[0].ydup == 0.0
    agrees_with_avl(path, g)


def test_commas_and_tabs_separate_list_directed_numbers(tmp_path):
    """Commas (and, in gfortran, tabs) separate list-directed values; commas also separate the
    counted numbers of a SECTION line."""
    text = "W\n0.0\n0,0,0.0\n10,\t1,\t10\n0.25\t0\t0\nSURFACE\nWing\n8,1.0,12,1.0\nYDUPLICATE\n0.0\n"
    text += "SECTION\n0,0,0,1,0\nSECTION\n0, 5, 0, 1, 0\n"
    path, g = read(tmp_path, text)
    assert (g.sref, g.cref, g.bref, g.ref) == (10.0, 1.0, 10.0, (0.25, 0.0, 0.0))
    assert [c.yle for c in g.surfaces[0].sections] == [0.0, 5.0]
    agrees_with_avl(path, g)


def test_words_on_a_counted_line_only_after_its_maximum(tmp_path):
    """A counted line (GETFLT) reads as many numbers as it has words, up to its maximum: words
    after all 4 numbers of the SURFACE line, or after a '!', are fine; after 2 they are a read
    error (AVL: 'Read error'), which the import names with the rule."""
    path, g = read(tmp_path, HEADER + WING.replace("8 1.0 12 1.0", "8 1.0 12 1.0 Nchord Cspace Nspan Sspace"))
    assert (g.surfaces[0].nspan, g.surfaces[0].sspace) == (12, 1.0)
    agrees_with_avl(path, g)
    path, g = read(tmp_path, HEADER + WING.replace("8 1.0 12 1.0", "7 1.0 ! Nchord Cspace"))
    assert (g.surfaces[0].nchord, g.surfaces[0].nspan) == (7, 0)
    line = refused(tmp_path, HEADER + WING.replace("8 1.0 12 1.0", "8 1.0 Nchord Cspace"))
    assert "line 8: SURFACE: Nspan: expected a number (got 'Nchord')" in line and "'!'" in line
    refused_by_avl(tmp_path / "bad.avl")


def test_a_tab_does_not_separate_counted_numbers(tmp_path):
    """GETFLT splits on blanks and commas only: a tab-separated SECTION line is one word to it."""
    line = refused(tmp_path, HEADER + WING.replace("0 5 0 1 0", "0\t5\t0\t1\t0"))
    assert "line 14: SECTION: expected at least 5 numbers" in line


def test_counts_are_rounded_as_avl_rounds_them(tmp_path):
    """Counts from counted lines are INT(x + 0.001): 7.9 strips are 7, 11.9995 are 12."""
    path, g = read(tmp_path, HEADER + WING.replace("8 1.0 12 1.0", "7.9 1.0 11.9995 1.0"))
    assert (g.surfaces[0].nchord, g.surfaces[0].nspan) == (7, 12)
    agrees_with_avl(path, g)


# --------------------------------------------------------------------------- items 2 and 3: Nspan


def test_nspan_zero_on_a_section(tmp_path):
    """Item 2: a SECTION's Nspan 0 is legal.  With the SURFACE line's Nspan it is ignored, as
    every section's Nspan is; on the last section it is always ignored; in per-section mode it
    makes an interval without strips (a hole with no vortices)."""
    path, g = read(tmp_path, HEADER + WING.replace("0 0 0 1 0\n", "0 0 0 1 0 0 0\n"))
    assert strips(g) == [12]
    agrees_with_avl(path, g)
    text = HEADER + "SURFACE\nWing\n8 1.0\nSECTION\n0 0 0 1 0 4 0\nSECTION\n0 1 0 1 0 0 0\n"
    text += "SECTION\n0 2 0 1 0 6 1\nSECTION\n0 5 0 1 0 0 0\n"
    path, g = read(tmp_path, text)
    assert strips(g) == [10]
    secs = [(c.yle, c.zle, c.nspan, c.sspace, c.line) for c in g.surfaces[0].sections]
    assert [iv.count for iv in surface_strips(g.path, 6, "Wing", 0, 0.0, secs)] == [4, 0, 6]
    agrees_with_avl(path, g)


def test_the_surface_nspan_is_the_total_over_the_surface(tmp_path):
    """Item 3, the issue's repro: the SURFACE line's Nspan (12) overrides the sections' values
    (here 1 on the first SECTION) and is the total over the surface: 12 strips per side."""
    path, g = read(tmp_path, HEADER + WING.replace("0 0 0 1 0\n", "0 0 0 1 0 1 0\n"))
    assert strips(g) == [12]
    agrees_with_avl(path, g)
    # three sections: the 12 strips are distributed over both intervals (4 and 8 for equal spacing)
    text = HEADER + WING.replace("8 1.0 12 1.0", "8 1.0 12 0.0").replace(
        "SECTION\n0 5 0 1 0\n", "SECTION\n0 5 0 1 0 1 0\nSECTION\n0 15 0 1 0 1 0\n"
    )
    path, g = read(tmp_path, text)
    s = g.surfaces[0]
    secs = [(c.yle, c.zle, c.nspan, c.sspace, c.line) for c in s.sections]
    assert [iv.count for iv in surface_strips(g.path, s.line, s.name, s.nspan, s.sspace, secs)] == [4, 8]
    agrees_with_avl(path, g)


def test_three_or_six_numbers_drop_nspan(tmp_path):
    """Nspan counts only with its Sspace: a SURFACE line of 3 numbers and a SECTION line of 6 drop
    it (AVL silently; the import says so)."""
    path, g = read(tmp_path, HEADER + WING.replace("8 1.0 12 1.0", "8 1.0 12").replace("0 5 0 1 0", "0 5 0 1 0 6"))
    assert g.surfaces[0].nspan == 0 and g.surfaces[0].sections[1].nspan == 0
    assert {"SURFACE", "SECTION"} <= set(g.notices.labels())
    agrees_with_avl(path, g)


# --------------------------------------------------------------------------- item 6: other valid input


def test_scale_with_a_zero_factor_flattens_that_coordinate(tmp_path):
    """SCALE has no special meaning for 0: it multiplies, so sz = 0 puts every section at z = dz."""
    text = HEADER + WING.replace("YDUPLICATE", "SCALE\n1 1 0\nTRANSLATE\n0 0 0.5\nYDUPLICATE").replace(
        "0 5 0 1 0", "0 5 1 1 0"
    )
    path, g = read(tmp_path, text)
    assert g.surfaces[0].scale == (1.0, 1.0, 0.0)
    agrees_with_avl(path, g)


def test_design_without_a_weight_and_short_control_lines(tmp_path):
    """DESIGN's weight defaults to 1; a CONTROL line's numbers are all optional (gain 1, Xhinge 0,
    hinge vector (0, 0, 0) unless all three are given, SgnDup 1 unless all six are given); the name
    ends at the first blank (a tab is part of it)."""
    sec = (
        "SECTION\n0 0 0 1 0\nDESIGN\ntwist\nCONTROL\nflap\nCONTROL\nail 2 0.7\nCONTROL\nslat -1 -0.15 0 1 0\n"
        "CONTROL\nelev 1 0.7 0 1 0 1 extra words\n"
    )
    text = HEADER + WING.replace("SECTION\n0 0 0 1 0\n", sec)
    path, g = read(tmp_path, text)
    c = g.surfaces[0].sections[0]
    assert [(d.name, d.weight) for d in c.designs] == [("twist", 1.0)]
    got = [(x.name, x.gain, x.xhinge, x.hinge, x.sgndup, x.given) for x in c.controls]
    assert got == [
        ("flap", 1.0, 0.0, (0.0, 0.0, 0.0), 1.0, 0),
        ("ail", 2.0, 0.7, (0.0, 0.0, 0.0), 1.0, 2),
        ("slat", -1.0, -0.15, (0.0, 1.0, 0.0), 1.0, 5),
        ("elev", 1.0, 0.7, (0.0, 1.0, 0.0), 1.0, 6),
    ]
    agrees_with_avl(path, g)


def test_a_quoted_afile_name_followed_by_x1_x2(tmp_path):
    """AFILE: a name in double quotes may contain blanks; text after the closing quote is AVL
    3.40's to ignore and AVL 3.32's X1 X2 (the import takes 3.32's reading with a notice, unless
    it is the whole chord 0 1, which needs none); a file not found is a flat plate, as in AVL."""
    (tmp_path / "my foil.dat").write_text("foil\n1 0\n0.5 0.05\n0 0\n0.5 -0.02\n1 0\n", encoding="utf-8")
    text = HEADER + WING.replace("SECTION\n0 5 0 1 0\n", 'AFILE\n"my foil.dat" 0 1\nSECTION\n0 5 0 1 0\n')
    text += 'AFILE\n"my foil.dat" 0.1 0.9\n'
    path, g = read(tmp_path, text)
    a0, a1 = (c.airfoil for c in g.surfaces[0].sections)
    assert a0.kind == a1.kind == "file" and a0.path.name == "my foil.dat"
    assert (a0.x1x2, a1.x1x2) == ((0.0, 1.0), (0.1, 0.9))
    assert [msg for (label, msg) in g.notices._items if label == "AFILE"] != []
    _, g = read(tmp_path, HEADER + WING + "AFILE\nmissing.dat\n")
    assert g.surfaces[0].sections[1].airfoil.kind == "flat"
    assert any("no airfoil file 'missing.dat'" in n for n in g.notices.lines("w.avl"))


def test_unknown_keywords_and_end_are_skipped(tmp_path):
    """An unknown keyword (END, 'SUR': a keyword is its first four letters) gets 'Line N ignored'
    and reading goes on; 'sectionXYZ' is SECTION; a line 'EOF' ends the input."""
    text = HEADER + "SUR\n" + WING.replace("SECTION\n0 5", "sectionXYZ\n0 5") + "END\nEOF\nthis is not read\n"
    path, g = read(tmp_path, text)
    assert len(g.surfaces[0].sections) == 2
    notices = g.notices.lines("w.avl")
    assert any(n.startswith("w.avl: lines 6 and 16: ignored:") for n in notices), notices
    agrees_with_avl(path, g)


def test_yduplicate_with_iysym(tmp_path):
    """Item 6: YDUPLICATE together with iYsym is accepted (AVL 3.32 only warns): the surface is
    mirrored once, with a notice."""
    from tunnel.io.avl_specimen import ImportOptions, specimen_toml

    path, g = read(tmp_path, HEADER.replace("0 0 0.0", "1 0 0.0") + WING)
    assert g.iysym == 1
    text, _, notices = specimen_toml(g, ImportOptions(airfoils="thin"), stem="w")
    assert text.count("[[surfaces]]") == 1 and 'kind = "mirrored"' in text
    assert any("YDUPLICATE: 0 with iYsym" in n for n in notices.lines("w.avl"))


# --------------------------------------------------------------------------- lexical rules


def test_comments_are_column_one_only(tmp_path):
    """'#' and '!' start a comment line in column 1 only; an indented '!' line where a keyword is
    expected is ignored ('Line N ignored'); an inline '!' ends a line; an inline '#' does not."""
    text = (
        HEADER
        + "# a comment\n! another\n   ! indented: not a comment\n"
        + WING.replace("0 5 0 1 0", "0 5 0 1 0 ! the tip")
    )
    path, g = read(tmp_path, text)
    assert g.surfaces[0].sections[1].yle == 5.0
    assert any(n.startswith("w.avl: line 8: ignored") for n in g.notices.lines("w.avl"))
    agrees_with_avl(path, g)
    line = refused(tmp_path, HEADER + WING.replace("0 5 0 1 0", "   ! not a comment\n0 5 0 1 0"))
    assert "line 14: SECTION: expected at least 5 numbers" in line


def test_keywords_of_a_surface_apply_wherever_they_sit_in_it(tmp_path):
    """A surface is built when the next SURFACE, BODY or the end comes, so SCALE, TRANSLATE and
    ANGLE after its sections still apply; a repeated one: the last wins."""
    text = HEADER + WING + "SCALE\n2 2 2\nANGLE\n1.0\nANGLE\n2.5\n"
    path, g = read(tmp_path, text)
    assert (g.surfaces[0].scale, g.surfaces[0].angle) == ((2.0, 2.0, 2.0), 2.5)
    agrees_with_avl(path, g)


def test_header_rules(tmp_path):
    """iYsym and iZsym are integers reduced to their sign; Sref, Cref, Bref <= 0 become 1; the CDp
    line is optional (a keyword there starts the body); a '/' ends a list-directed record."""
    text = "W\n0.0\n3 -2 0.5\n0 -1 / Bref read as 0\n0.25 0 0\n" + WING
    path, g = read(tmp_path, text)
    assert (g.iysym, g.izsym, g.zsym) == (1, -1, 0.5)
    assert (g.sref, g.cref, g.bref, g.cdp) == (1.0, 1.0, 1.0, 0.0)
    assert any("header: Sref 0, Cref -1, Bref 0 taken as 1.0" in n for n in g.notices.lines("w.avl"))
    line = refused(tmp_path, "W\n0.0\n0.0 0 0\n10 1 10\n0 0 0\n" + WING)
    assert "line 3: header: iYsym: expected a whole number" in line
    refused_by_avl(tmp_path / "bad.avl")


@pytest.mark.parametrize(
    "text, expected",
    [
        ("", "line 1: header: empty file"),
        ("W\n0\n0 0\n", "line 3: header: expected 3 numbers iYsym iZsym Zsym (got 2)"),
        ("W\n0\n0 0 0\n10 1\n", "line 4: header: expected 3 numbers Sref Cref Bref (got 2)"),
        ("W\nMach\n", "line 2: header: Mach: expected a number (got 'Mach')"),
        ("W\n0\n0 0 0\n10 nan 10\n", "line 4: header: Cref: finite numbers only"),
        (HEADER, "no SURFACE"),
        (HEADER + "SURFACE\nWing\n8\n", "line 8: SURFACE: expected at least 2 numbers"),
        (HEADER + WING.replace("0 5 0 1 0", "0 5 0 1"), "line 14: SECTION: expected at least 5 numbers"),
        (HEADER + "SURFACE\nWing\n8 1.0 6 1.0\nSECTION\n0 0 0 2 0\n", "line 6: SURFACE: 'Wing' needs at least two"),
        (HEADER + WING + "NACA 2412\nSECTION\n0 6 0 1 0\n", "line 16: NACA: expected the designation's digits"),
        (HEADER + WING + "CONTROL\nail one\n", "line 16: CONTROL: gain: expected a number (got 'one')"),
        (HEADER + WING + "CLAF\n", "line 15: CLAF: missing CLaf (end of file)"),
        (HEADER + WING.replace("YDUPLICATE\n0.0\n", "YDUPLICATE\nzero\n"), "line 10: YDUPLICATE: Ydupl"),
        (HEADER + WING + "COMPONENT\n1.0\n", "line 16: COMPONENT: Lcomp: expected a whole number"),
    ],
)
def test_what_avl_refuses_is_one_line(tmp_path, text, expected):
    """What AVL's reader refuses (a read error, a missing number: gfortran stops at the end of the
    record; fewer than two sections; a CONTROL without a name) is one line naming the line."""
    line = refused(tmp_path, text)
    assert expected in line, line


def test_naca_on_one_line_says_where_the_digits_go(tmp_path):
    """'NACA 2412' on one line: AVL takes the next line as the digits and fails on it; the one-line
    error says where the designation goes."""
    line = refused(tmp_path, HEADER + WING + "NACA 2412\nSECTION\n0 6 0 1 0\n")
    assert "goes on the line after NACA" in line
    refused_by_avl(tmp_path / "bad.avl")


def test_version_forms_of_airfoils(tmp_path):
    """AVL 3.40 reads X1 X2 on the keyword line (``NACA 0.1 0.9``); 3.32 after the digits on the
    data line.  Both are read, the 3.32 one with a notice; a 5-digit NACA code, which AVL decodes
    as garbage, is named as written, with a notice; AIRFOIL's 3.32 header line is skipped with a
    notice; CLAF outside (0, 2) is reset to 1 as AVL does."""
    text = HEADER + WING.replace("SECTION\n0 5 0 1 0\n", "NACA 0.1 0.9\n2412\nSECTION\n0 5 0 1 0\n")
    text += "NACA\n23012 0.0 0.8\nCLAF\n2.5\n"
    path, g = read(tmp_path, text)
    a0, a1 = (c.airfoil for c in g.surfaces[0].sections)
    assert (a0.naca, a0.x1x2) == ("2412", (0.1, 0.9))
    assert (a1.naca, a1.x1x2) == ("23012", (0.0, 0.8))
    assert g.surfaces[0].sections[1].claf == 1.0
    labels = g.notices.labels()
    assert labels.count("NACA") == 2 and "CLAF" in labels
    foil = "AIRFOIL\nmyfoil 0 1\n1 0\n0.5 0.05\n0 0\n0.5 -0.02\n1 0\n"
    _, g = read(tmp_path, HEADER + WING + foil)
    assert len(g.surfaces[0].sections[1].airfoil.coordinates) == 5
    assert "AIRFOIL" in g.notices.labels()


def test_misplaced_keywords_are_skipped_with_their_data(tmp_path):
    """A keyword without its owner (SECTION before any SURFACE, NACA before a SECTION) gets
    'Misplaced line' in AVL; its data line is then read as a keyword and ignored."""
    text = HEADER + "SECTION\n0 0 0 1 0\n" + WING.replace("SECTION\n0 0", "NACA\n0012\nSECTION\n0 0")
    path, g = read(tmp_path, text)
    assert len(g.surfaces[0].sections) == 2 and g.surfaces[0].sections[0].airfoil is None
    notices = g.notices.lines("w.avl")
    assert any(n.startswith("w.avl: line 6: SECTION: outside a SURFACE") for n in notices), notices
    assert any(n.startswith("w.avl: line 13: NACA: outside a SECTION") for n in notices), notices
    agrees_with_avl(path, g)


# --------------------------------------------------------------------------- item 9: notice wording


def test_notice_wording():
    """Item 9: a list of line numbers ends with 'and N more' after six; one line is 'line N'."""
    assert line_list([5]) == "line 5"
    assert line_list([9, 3, 5]) == "lines 3, 5 and 9"
    assert line_list(list(range(1, 11))) == "lines 1, 2, 3, 4, 5, 6 and 4 more"


def test_expected_one_number_is_singular(tmp_path):
    line = refused(tmp_path, HEADER + WING.replace("YDUPLICATE\n0.0\n", "YDUPLICATE\n"))
    assert "expected 1 number Ydupl" in line or "YDUPLICATE: Ydupl: expected a number" in line, line
    assert "1 numbers" not in line


def test_x1_x2_of_the_whole_chord_needs_no_notice(tmp_path):
    """Item 9: X1 X2 = 0 1 is the whole airfoil: no notice; 0.2 1 is a part of it: one."""
    from tunnel.io.avl_specimen import ImportOptions, specimen_toml

    for x12, expect in (("0.0 1.0", False), ("0.2 1.0", True)):
        _, g = read(tmp_path, HEADER + WING + f"NACA {x12}\n2412\n")
        _, _, notices = specimen_toml(g, ImportOptions(airfoils="thin"), stem="w")
        assert ("airfoil X1 X2" in notices.labels()) == expect


# --------------------------------------------------------------------------- more AVL behaviour


def test_strips_agree_with_avl_on_spacing_variants(tmp_path):
    """Strip counts of per-section and surface modes with every Sspace kind (cosine, sine,
    -sine, equal, blends, beyond 3) and the snapping of interior sections, against AVL's."""
    for ss in ("1.0", "2.0", "-2.0", "0.0", "3.0", "-1.5", "2.5", "-0.5", "3.5"):
        text = HEADER + WING.replace("8 1.0 12 1.0", f"8 1.0 17 {ss}").replace(
            "SECTION\n0 5 0 1 0\n", "SECTION\n0.1 1.3 0 0.9 0\nSECTION\n0.2 3.1 0.2 0.8 0\nSECTION\n0.4 5 0.4 0.5 0\n"
        )
        path, g = read(tmp_path, text)
        assert strips(g) == [17]
        agrees_with_avl(path, g)
    text = (
        HEADER + "SURFACE\nWing\n8 1.0\nSECTION\n0 0 0 1 0 5 -2.0\nSECTION\n0 2 0 1 0 7 1.5\nSECTION\n0 5 0 1 0 3 2\n"
    )
    path, g = read(tmp_path, text)
    assert strips(g) == [12]
    agrees_with_avl(path, g)


def test_two_sections_on_one_strip_edge_are_refused(tmp_path):
    """Surface mode: each interior section takes its nearest strip edge; two on one edge stop AVL
    ('Cannot adjust spanwise spacing'): one line naming the sections and the remedy."""
    text = HEADER + WING.replace("8 1.0 12 1.0", "8 1.0 3 0.0").replace(
        "SECTION\n0 5 0 1 0\n", "SECTION\n0 0.2 0 1 0\nSECTION\n0 0.3 0 1 0\nSECTION\n0 5 0 1 0\n"
    )
    path, g = read(tmp_path, text, "bad.avl")
    with pytest.raises(InputError) as info:
        strips(g)
    line = str(info.value)
    assert line.startswith(f"{path}: line 14: SECTION: ") and "\n" not in line
    assert "fall on one strip edge" in line and "Cannot adjust spanwise spacing" in line
    refused_by_avl(tmp_path / "bad.avl")


def test_strip_edges_are_avls(tmp_path):
    """The strip edges themselves, not only their count: AVL's strip-edge leading-edge points
    (optvl's RLE1/RLE2) against the import's, after SCALE (a z factor making dihedral) and
    TRANSLATE, in surface mode with snapping: 1e-9 of the span (AVL computes in double
    precision; its edges and the import's differ at 1e-10)."""
    if not have_optvl():
        pytest.skip("optvl (the avl extra) is not installed")
    text = HEADER + (
        "SURFACE\nWing\n8 1.0 30 0.25\nSCALE\n1 1 0.1\nTRANSLATE\n0.1 0 0.2\nSECTION\n0 0 0 1 0\n"
        "SECTION\n0 1 1 1 0\nSECTION\n0.2 2.5 2.5 0.9 0\nSECTION\n0.4 4 4 0.8 0\nSECTION\n0.6 5 5 0.4 0\n"
    )
    path, g = read(tmp_path, text)
    s = g.surfaces[0]
    secs = [(c.yle, c.zle, c.nspan, c.sspace, c.line) for c in s.sections]
    le = np.array([[c.xle * 1 + 0.1, c.yle, c.zle * 0.1 + 0.2] for c in s.sections])
    left, right = [], []
    for iv in surface_strips(g.path, s.line, s.name, s.nspan, s.sspace, secs):
        for j in range(iv.count):
            left.append(le[iv.k] + iv.edges[j] * (le[iv.k + 1] - le[iv.k]))
            right.append(le[iv.k] + iv.edges[j + 1] * (le[iv.k + 1] - le[iv.k]))
    data = avl(path)
    np.testing.assert_allclose(np.array(data["rle1"]), np.array(left), rtol=0, atol=1e-9 * 5)
    np.testing.assert_allclose(np.array(data["rle2"]), np.array(right), rtol=0, atol=1e-9 * 5)
