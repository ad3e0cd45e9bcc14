# Toray T800/3900-2 slit-tape AFP prepreg at 65.5 degC: one AFP ply (material afp_ud).
#
# Source: the measured characterization condensed in shared/reference/afp-forming-brief.md
# ("Material card, T800/3900-2 at 65.5 degC"); the numbers below are copied from it.
#
# Use it from a deck with
#   include: [../materials/t800-3900-2.yaml]      # path relative to the including deck
#   parts:
#     ply:
#       section: {material: t800_3900_2, thickness: 0.23}
#
# Units: the scalar values carry their units; the curve and table values (transverse stress,
# G*cos(phi)) are plain numbers in GPa, the stress unit of the default system mm/ms/kg. A deck
# with another unit system must convert them (e.g. with transverse.scale and shear.scale).
#
# The measured data of the brief that are not part of the card (tow width, thicknesses,
# single-tow bending stiffness, the friction table) are listed at the end of this file.

curves:
  # Transverse (direction 2) stress [GPa] versus log strain, final calibrated curve: peak near
  # 8 % log strain, softening after it (tows tear apart).
  t800_3900_2_transverse:
    points:
      - [0,    0]
      - [0.02, 2.1e-5]
      - [0.04, 3.1e-5]
      - [0.06, 3.7e-5]
      - [0.08, 3.8e-5]
      - [0.10, 3.7e-5]
      - [0.15, 3.1e-5]
      - [0.20, 2.7e-5]
      - [0.30, 2.5e-5]

materials:
  t800_3900_2:
    type: afp_ud
    density: "1.193e-6 kg/mm^3"        # density used in the reference card
    kinematics: ud                     # tows slip past each other; direction 2 stays normal to 1
    rupture_strain: 0.10               # rupture starts near eps_ln = 0.10 (tensile test, matrix)
    fibre:
      E1: "20 GPa"                     # numerical choice: no visible fibre strain, usable time step
    transverse:
      curve: t800_3900_2_transverse
    shear:
      # Measured shear modulus in the reference code's (PAM-FORM) convention: cos(phi) and
      # G*cos(phi) [GPa], phi the picture-frame angle (phi = 90 deg - gamma, cos(phi) = sin(gamma)),
      # G = tau / tan(gamma).
      # scale 1 is the measured curve. Validation forming was most realistic with this curve
      # scaled by 2: run with  --set materials.t800_3900_2.shear.scale=2  (or sweep the scale).
      reference_table:
        cos_phi:   [0,        0.000707, 0.001415, 0.001769, 0.002122, 0.00283,  0.003539, 0.00531,
                    0.007084, 0.010635, 0.014192, 0.017756, 0.021326, 0.028484, 0.035668, 0.042876,
                    0.05011,  0.057369, 0.071961, 0.108879, 0.146421, 0.223382, 0.2628,   0.302843,
                    0.343511, 0.384803, 0.426721, 0.469264, 0.512432, 0.556225, 0.600643, 0.645685]
        G_cos_phi: [0,        5.0e-6,   6.0e-6,   7.0e-6,   7.0e-6,   8.0e-6,   9.0e-6,   1.0e-5,
                    1.1e-5,   1.1e-5,   1.2e-5,   1.2e-5,   1.2e-5,   1.3e-5,   1.4e-5,   1.4e-5,
                    1.4e-5,   1.5e-5,   1.5e-5,   1.5e-5,   1.4e-5,   1.3e-5,   1.1e-5,   9.0e-6,
                    6.0e-6,   4.0e-6,   1.0e-9,   1.0e-9,   1.0e-9,   1.0e-9,   1.0e-9,   1.0e-9]
      scale: 1
      poisson: 0.3                     # parent sheet Poisson ratio
      # viscosity: none (default). The picture-frame test used a small constant viscosity for
      # damping: --set 'materials.t800_3900_2.shear.viscosity={model: constant, eta: "1e-3 MPa*s"}'
    bending:
      # bending moduli after calibration (measured: 0 deg 1.718 GPa, 90 deg 7.69e-4 GPa)
      E1: "1.727 GPa"
      E2: "7.19e-4 GPa"

# Data that are not part of the material card:
# - tow width 6.35 mm (1/4"), areal weight 195 g/m^2 (data sheet);
# - ply thickness 0.23 mm (single tow, micrometer, 8 measurements, std 0.031): a section value
#   (parts.<name>.section.thickness), not a material value;
# - 4-layer laminate 0.87 mm (10 measurements, std 0.035); the picture-frame specimen (one shell
#   layer for the 4-layer laminate) was 0.956 mm thick;
# - bending stiffness of a single tow, b = 6.35 mm, t = 0.23 mm (cantilever): 0 deg 11.06 N*mm^2
#   (std 1.45, 14 tests), 90 deg 4.95e-3 N*mm^2 (std 2.85e-3); E_b = 12 B / (b t^3);
# - friction (dynamic Coulomb, horizontal-plane sled test at 65.5 degC, pressure 7.848e-4 N/mm^2),
#   for the contact definitions; "0" and "90" mean sliding along and across the fibres
#   (orthotropic friction):
#     aluminium / bladder (thick)   0.32
#     aluminium / bladder (thin)    0.34
#     ply 0 / bladder (thick)       1.63
#     ply 90 / bladder (thick)      1.33
#     ply 0 / ply 0                 1.37
#     ply 0 / ply 90                0.88
#     aluminium / release ply       0.22
#     ply 0 / bladder (thin)        1.68
#     ply 90 / bladder (thin)       1.31
#     ply 90 / ply 90               1.14
#   Static friction grew with dwell time (1.5 to 6.5 after 10 s). Tack between plies: a
#   separation stress of 1.0e-2 MPa gave realistic results.

