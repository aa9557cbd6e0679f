"""Writes ``aerosandbox_glider.avl`` (and its airfoil files) with AeroSandbox's AVL writer.

The file is committed; this script documents how it was made.  It needs AeroSandbox
(``pip install aerosandbox``), which the package itself does not depend on for this.
Run from this directory:  python make_aerosandbox_avl.py

The airplane: a tapered wing with a dihedral break and 2 deg washout at the tip, a
horizontal tail and a vertical fin, lengths in feet.  The numbers are chosen for the
test of ``tunnel import avl`` (tests/io/test_import_avl.py), which checks the specimen
against them.
"""

import aerosandbox as asb

wing = asb.Wing(
    name="Main Wing",
    symmetric=True,
    xsecs=[
        asb.WingXSec(xyz_le=[0.0, 0.0, 0.0], chord=4.0, twist=2.0, airfoil=asb.Airfoil("naca2412")),
        asb.WingXSec(xyz_le=[0.25, 6.0, 0.0], chord=3.5, twist=2.0, airfoil=asb.Airfoil("naca2412")),
        asb.WingXSec(xyz_le=[0.75, 12.0, 0.8], chord=2.5, twist=0.0, airfoil=asb.Airfoil("naca2412")),
    ],
)
htail = asb.Wing(
    name="Horizontal Stabilizer",
    symmetric=True,
    xsecs=[
        asb.WingXSec(xyz_le=[14.0, 0.0, 0.5], chord=2.5, twist=-2.0, airfoil=asb.Airfoil("naca0012")),
        asb.WingXSec(xyz_le=[14.5, 4.0, 0.5], chord=1.8, twist=-2.0, airfoil=asb.Airfoil("naca0012")),
    ],
)
fin = asb.Wing(
    name="Vertical Stabilizer",
    symmetric=False,
    xsecs=[
        asb.WingXSec(xyz_le=[14.0, 0.0, 0.5], chord=2.8, twist=0.0, airfoil=asb.Airfoil("naca0012")),
        asb.WingXSec(xyz_le=[15.2, 0.0, 4.0], chord=1.6, twist=0.0, airfoil=asb.Airfoil("naca0012")),
    ],
)
airplane = asb.Airplane(
    name="Glider",
    xyz_ref=[1.0, 0.0, 0.0],
    wings=[wing, htail, fin],
    s_ref=wing.area(),
    c_ref=wing.mean_aerodynamic_chord(),
    b_ref=wing.span(),
)

if __name__ == "__main__":
    airplane.export_AVL("aerosandbox_glider.avl")
