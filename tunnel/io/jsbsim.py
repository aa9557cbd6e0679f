"""A JSBSim aircraft from the tunnel's runs: the table model (`tunnel.results.table_model`) as
JSBSim's XML (``<name>/<name>.xml``, JSBSim-ML 2.0), and its flight in the `jsbsim` package.

The file (layout of JSBSim's FGAircraft, FGMassBalance and FGAerodynamics, jsbsim 1.3.3):

- ``metrics``: the specimen's reference area, span and chord; AERORP at its moment centre;
- ``mass_balance``: weight and inertia about the moment centre, which is the CG (JSBSim's
  ``ixz`` is minus Etkin's Ixz = integral of x z dm, the specimen's: measured, a positive XML
  ixz and a rolling moment give a negative yaw acceleration); the CG at the moment centre;
- ``ground_reactions``: empty (JSBSim requires the element; the model flies only);
- ``external_reactions``: a force ``thrust`` along body x through the CG, its magnitude the
  property ``external_reactions/thrust/magnitude`` [lbf] (JSBSim's trim needs an engine; the
  thrust of a level-flight start is set here instead, from `tunnel.flight.trim`);
- ``aerodynamics``: the control surfaces' deflections as properties ``fcs/tunnel/<name>-deg``
  (declared, 0; the specimen's sign convention), helper functions for the nondimensional rates,
  then the six body axes
  (X, Y, Z forces; ROLL, PITCH, YAW moments about AERORP), each a sum of the model's tables
  times q S (and b or c), each table with its source runs (file and sha256) in a comment.

Locations are in JSBSim's structural frame (x aft, y right, z up) in inches; the moment
centre is body-axis (x forward, z down) in the specimen's units, converted with
`tunnel.conventions.convert`.  The all-moving tail's incidence, when the model has the pitch
control, is ``fcs/elevator-pos-rad`` (leading edge up positive, nose down, as JSBSim's
elevator; set it directly, there is no flight control system).
"""

from __future__ import annotations

import datetime as _dt
import hashlib
from pathlib import Path
from xml.sax.saxutils import escape

from tunnel.results.table_model import TableModel

__all__ = [
    "aircraft_xml",
    "write_aircraft",
    "file_sha256",
    "control_property",
    "RATE_PROPERTIES",
    "TAIL_PROPERTY",
    "STALL_PROPERTY",
]

#: The property of each rate factor of a table (`tunnel.results.table_model.Table.factor`).
RATE_PROPERTIES = {"p": "aero/tunnel/p-b2v", "q": "aero/tunnel/q-c2v", "r": "aero/tunnel/r-b2v"}
#: The pitch control's property, degrees (a function of fcs/elevator-pos-rad).
TAIL_PROPERTY = "aero/tunnel/tail-incidence-deg"
#: The airplane alpha [deg] at which the static sweep first has a stalled wing panel.
STALL_PROPERTY = "aero/tunnel/stall-alpha-deg"
_AXIS_VARIABLE = {
    "alpha_deg": "aero/alpha-deg",
    "beta_deg": "aero/beta-deg",
    "tail_incidence_deg": TAIL_PROPERTY,
    "omega_b2v": "aero/tunnel/coning-b2v",
}
_AXES = (("X", "CX"), ("Y", "CY"), ("Z", "CZ"), ("ROLL", "Cl"), ("PITCH", "Cm"), ("YAW", "Cn"))
_LENGTH = {"Cl": "metrics/bw-ft", "Cm": "metrics/cbarw-ft", "Cn": "metrics/bw-ft"}


def _num(x: float) -> str:
    return f"{float(x):.10g}"


def control_property(name: str) -> str:
    """The property of a control surface's deflection [deg] in the aircraft (declared in it, 0)."""
    return f"fcs/tunnel/{name}-deg"


def _variable(axis: str) -> str:
    return control_property(axis.split(":", 1)[1]) if axis.startswith("control:") else _AXIS_VARIABLE[axis]


def _table(table, indent: str) -> str:
    names = [n for n, _ in table.axes]
    vals = table.values
    lines = [f"{indent}<table>"]
    if len(names) == 1:
        lines.append(f"{indent}  <independentVar>{_variable(names[0])}</independentVar>")
        lines.append(f"{indent}  <tableData>")
        for a, v in zip(table.axes[0][1], vals):
            lines.append(f"{indent}    {_num(a):>10} {_num(v):>18}")
    else:
        lines.append(f'{indent}  <independentVar lookup="row">{_variable(names[0])}</independentVar>')
        lines.append(f'{indent}  <independentVar lookup="column">{_variable(names[1])}</independentVar>')
        lines.append(f"{indent}  <tableData>")
        lines.append(f"{indent}    {'':>10} " + " ".join(f"{_num(c):>18}" for c in table.axes[1][1]))
        for a, row in zip(table.axes[0][1], vals):
            lines.append(f"{indent}    {_num(a):>10} " + " ".join(f"{_num(v):>18}" for v in row))
    lines.append(f"{indent}  </tableData>")
    lines.append(f"{indent}</table>")
    return "\n".join(lines)


def _comment(text: str) -> str:
    return "<!-- " + text.replace("--", "- -") + " -->"


def _rate_functions(model: TableModel, indent: str) -> list[str]:
    """p b/2V, q c/2V, r b/2V (with rotary data: W and the oscillatory parts w - W (2V/b) v_hat)."""
    p, q, r = ("velocities/p-aero-rad_sec", "velocities/q-aero-rad_sec", "velocities/r-aero-rad_sec")
    v1 = (
        "<product><cos><property>aero/alpha-rad</property></cos><cos><property>aero/beta-rad</property></cos></product>"
    )
    v2 = "<sin><property>aero/beta-rad</property></sin>"
    v3 = (
        "<product><sin><property>aero/alpha-rad</property></sin><cos><property>aero/beta-rad</property></cos></product>"
    )
    out = []
    if model.rotary:
        out.append(
            f'{indent}<function name="aero/tunnel/coning-b2v">\n'
            f"{indent}  <description>W = Omega b/2V: the body rate along the velocity, (p v1 + q v2 + r v3) b/2V"
            "</description>\n"
            f"{indent}  <product><property>aero/bi2vel</property><sum>"
            f"<product><property>{p}</property>{v1}</product>"
            f"<product><property>{q}</property>{v2}</product>"
            f"<product><property>{r}</property>{v3}</product></sum></product>\n"
            f"{indent}</function>"
        )
        w = "<property>aero/tunnel/coning-b2v</property>"
        parts = {
            "p": (
                f"<product><property>{p}</property><property>aero/bi2vel</property></product>",
                f"<product>{w}{v1}</product>",
            ),
            "q": (
                f"<product><property>{q}</property><property>aero/ci2vel</property></product>",
                f"<product>{w}{v2}<property>metrics/cbarw-ft</property>"
                "<quotient><value>1</value><property>metrics/bw-ft</property></quotient></product>",
            ),
            "r": (
                f"<product><property>{r}</property><property>aero/bi2vel</property></product>",
                f"<product>{w}{v3}</product>",
            ),
        }
        for k, (whole, coning) in parts.items():
            out.append(
                f'{indent}<function name="{RATE_PROPERTIES[k]}">\n'
                f"{indent}  <description>the oscillatory part of the {k} rate, nondimensional (the rate less "
                "its coning part)</description>\n"
                f"{indent}  <difference>{whole}{coning}</difference>\n"
                f"{indent}</function>"
            )
    else:
        for k, (prop, ref) in {"p": (p, "bi2vel"), "q": (q, "ci2vel"), "r": (r, "bi2vel")}.items():
            out.append(
                f'{indent}<function name="{RATE_PROPERTIES[k]}">\n'
                f"{indent}  <product><property>{prop}</property><property>aero/{ref}</property></product>\n"
                f"{indent}</function>"
            )
    return out


def aircraft_xml(
    model: TableModel, specimen, name: str, *, sources: list[tuple[str, str]], stall_alpha_deg: float | None,
    version: str = "", specimen_sha256: str = "",
) -> str:  # fmt: skip
    """The JSBSim-ML 2.0 text of the aircraft (module docstring).

    Parameters
    ----------
    model : tunnel.results.table_model.TableModel
    specimen : tunnel.specimen.Specimen
        Reference values, moment centre and mass properties (required: [mass]).
    name : str
        The aircraft's name (``fdm_config name``).
    sources : list of (file, sha256)
        Every result file the model was built from, for the header.
    stall_alpha_deg : float or None
        Written as the constant property ``aero/tunnel/stall-alpha-deg`` (the driver's stall event).
    """
    from tunnel.conventions import convert

    if specimen.mass is None:
        raise ValueError("mass: the JSBSim aircraft needs the specimen's [mass] block")
    u = specimen.units

    def eng(value, quantity):
        return convert(float(value), quantity, u, "ft-slug-s")

    S, b, c = (
        eng(specimen.reference_area, "area"),
        eng(specimen.reference_span, "length"),
        eng(specimen.reference_chord, "length"),
    )
    mc = [eng(x, "length") for x in specimen.moment_center]
    loc = (-12.0 * mc[0], 12.0 * mc[1], -12.0 * mc[2])  # structural frame: x aft, y right, z up [in]
    where = f"<x>{_num(loc[0] + 0.0)}</x> <y>{_num(loc[1] + 0.0)}</y> <z>{_num(loc[2] + 0.0)}</z>"
    m = specimen.mass
    weight = eng(m.weight, "force")
    inertia = {k: eng(getattr(m, k), "inertia") for k in ("Ixx", "Iyy", "Izz", "Ixz")}
    today = _dt.date.today().isoformat()
    ind = "    "
    xml = [
        '<?xml version="1.0"?>',
        _comment(
            f"Written by tunnel {version} (tunnel export jsbsim): a quasi-steady table model of "
            f"{specimen.name} from {len(sources)} result file(s).  Regenerate it, do not edit it."
        ),
        f'<fdm_config name="{escape(name)}" version="2.0" release="ALPHA">',
        "  <fileheader>",
        "    <author>tunnel export jsbsim</author>",
        f"    <filecreationdate>{today}</filecreationdate>",
        f"    <version>tunnel {escape(version)}</version>",
        f"    <description>{escape(specimen.name)}: aerodynamic tables from the tunnel's rigs (body axes, moments "
        "about the moment centre = CG)</description>",
        f"    <note>specimen {escape(specimen.source_path or specimen.name)} sha256 {specimen_sha256}</note>",
    ]
    for path, sha in sources:
        xml.append(f"    <note>source {escape(path)} sha256 {sha}</note>")
    for note in model.notes:
        xml.append(f"    <note>{escape(note)}</note>")
    xml += [
        "  </fileheader>",
        "  <metrics>",
        f'    <wingarea unit="FT2"> {_num(S)} </wingarea>',
        f'    <wingspan unit="FT"> {_num(b)} </wingspan>',
        f'    <chord unit="FT"> {_num(c)} </chord>',
        f'    <location name="AERORP" unit="IN"> {where} </location>',
        "  </metrics>",
        "  <mass_balance>",
        f'    <ixx unit="SLUG*FT2"> {_num(inertia["Ixx"])} </ixx>',
        f'    <iyy unit="SLUG*FT2"> {_num(inertia["Iyy"])} </iyy>',
        f'    <izz unit="SLUG*FT2"> {_num(inertia["Izz"])} </izz>',
        "    " + _comment("JSBSim's ixz is minus Etkin's Ixz (the specimen's)"),
        f'    <ixz unit="SLUG*FT2"> {_num(-inertia["Ixz"] + 0.0)} </ixz>',
        f'    <emptywt unit="LBS"> {_num(weight)} </emptywt>',
        f'    <location name="CG" unit="IN"> {where} </location>',
        "  </mass_balance>",
        "  " + _comment("no landing gear: the element is required, the model only flies"),
        "  <ground_reactions/>",
        "  <external_reactions>",
        "    " + _comment("thrust along body x through the CG: external_reactions/thrust/magnitude [lbf]"),
        '    <force name="thrust" frame="BODY" unit="LBS">',
        f'      <location unit="IN"> {where} </location>',
        "      <direction> <x>1</x> <y>0</y> <z>0</z> </direction>",
        "    </force>",
        "  </external_reactions>",
        "  <aerodynamics>",
    ]
    for control in model.controls:
        xml.append(ind + _comment(f"the control {control}'s deflection [deg], the specimen's sense; set it directly"))
        xml.append(f'{ind}<property value="0">{control_property(control)}</property>')
    xml += _rate_functions(model, ind)
    if model.tail_incidence_deg is not None:
        xml.append(
            f'{ind}<function name="{TAIL_PROPERTY}">\n'
            f"{ind}  <description>the all-moving tail's incidence [deg]: fcs/elevator-pos-rad in degrees"
            "</description>\n"
            f"{ind}  <product><property>fcs/elevator-pos-rad</property><value>57.29577951308232</value></product>\n"
            f"{ind}</function>"
        )
    if stall_alpha_deg is not None:
        xml.append(
            f'{ind}<function name="{STALL_PROPERTY}">\n'
            f"{ind}  <description>the alpha [deg] at which the static sweep first has a stalled wing panel"
            "</description>\n"
            f"{ind}  <value>{_num(stall_alpha_deg)}</value>\n"
            f"{ind}</function>"
        )
    for axis, coefficient in _AXES:
        xml.append(f'{ind}<axis name="{axis}">')
        for t in (t for t in model.tables if t.coefficient == coefficient):
            for s in t.sources:
                xml.append(f"{ind}  " + _comment(f"source: {s.path} (sha256 {s.sha256}): {s.what}"))
            xml.append(f'{ind}  <function name="aero/coefficient/{t.name}">')
            xml.append(f"{ind}    <description>{escape(t.description)}</description>")
            xml.append(f"{ind}    <product>")
            xml.append(f"{ind}      <property>aero/qbar-area</property>")
            if coefficient in _LENGTH:
                xml.append(f"{ind}      <property>{_LENGTH[coefficient]}</property>")
            if t.factor is not None:
                xml.append(f"{ind}      <property>{RATE_PROPERTIES[t.factor]}</property>")
            xml.append(_table(t, ind + "      "))
            xml.append(f"{ind}    </product>")
            xml.append(f"{ind}  </function>")
        xml.append(f"{ind}</axis>")
    xml += ["  </aerodynamics>", "</fdm_config>", ""]
    return "\n".join(xml)


def write_aircraft(directory, name: str, text: str) -> list[Path]:
    """Write ``<directory>/<name>.xml`` through the output transaction (its lock; the old file
    kept whole until the new one is complete).  Returns the paths written."""
    from tunnel.io.transaction import Transaction

    directory = Path(directory)
    target = directory / f"{name}.xml"
    with Transaction(target) as txn:
        (txn.staging / target.name).write_text(text, encoding="utf-8")
        return txn.commit()


def file_sha256(path) -> str:
    """sha256 of a file's bytes."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()
