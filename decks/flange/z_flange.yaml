# Curved Z-flange formed by an inflating bladder (brief, last section): 36 plies
# [0/+45/-45/0]9 of T800/3900-2, 0.178 mm each (6.4 mm), 76.2 x 76.2 mm, on the subscale tool
# (radius 254 mm at the bottom, 285.8 mm at the top), pressed by a bladder fed with air at
# 65.6 C until the regulator closes at 2.5 psi. Turned over (tool below, bladder above): the
# laminate lies 25.4 mm on the top flange, its overhang pressed over the upper radius, the
# 45 deg web and the lower radius. 0 deg = radial; one common mesh with per-ply fibre angles;
# 4 mm shells, 30 ms; two-way neighbour plies; damping q = 0.3 /ms on every part.
# Compared with: the brief's in-ply shear (about 4 deg), transverse strain at the top of the
# upstand (0.02), the +-45 deg tows (44-47 deg) and the top plies' delamination at the lower
# radius.
#   afpform run decks/flange/z_flange.yaml --set 'fluid_cells.bladder.gas.inflow.max_pressure=1.0 psi'
# Choices where the brief is silent and results: docs/flange.md; summary: docs/validation.md,
# "Flanges".
afpform: 1
title: Curved Z-flange, 36 plies [0/45/-45/0]9, bladder at 2.5 psi
include: [../materials/t800-3900-2.yaml]
materials:
  t800_3900_2:
    fibre: {E1: "2.5 GPa", compression_modulus: "0.25 GPa"}
    transverse: {compression_modulus: "0.1 GPa"}
  bladder_film: {type: neo_hookean, density: 1.1e-6, mu: "2 MPa", bending_factor: 0.01}
curves:
  fill: {x: [0, 5, 1000], y: [0, 1, 1]}
laminates:
  lam:
    plate: {size: [76.2, 76.2], element_size: 4, origin: [235.0, -38.1, 31.839]}
    material: t800_3900_2
    thickness: 0.178
    plies: [0, 45, -45, 0]
    repeat: 9
    contact: {friction: {along: 1.37, across: 1.14}, tack: "1.0e-2 MPa"}
    ply_contacts:
      - {master: tool, friction: 0.22}
      - {master: bladder, friction: 1.63, two_way: false}
parts:
  tool:
    rigid:
      surface:
        curved_flange_tool: {radius_bottom: 254, radius_top: 285.8, height: 31.75,
                             flange_width: 30, bottom_flange_width: 50, fillet_radius: 6.35,
                             length_angle: 30, h: 2}
  bladder:
    mesh: {file: {path: bladder_z_3mm.vtu}}
    section: {material: bladder_film, thickness: 0.3}
    damping: {q: 0.2}
sets:
  bladder_edge: {part: bladder, select: {boundary: true}}
boundary:
  - {set: bladder_edge, fix: translations}
fluid_cells:
  bladder:
    boundary: [{part: bladder}]
    initial_volume: 1 l
    gas:
      law: isothermal
      temperature: 65.6 degC
      inflow: {rate: "20 g/s", curve: fill, max_pressure: "2.5 psi"}
loads:
  gravity: {acceleration: [0, 0, -9.81e-3]}
  damping: [{q: 0.3}]
contacts:
  - {slave: bladder, master: lam_36, friction: 1.63, two_way: false}
  - {slave: bladder, master: tool, friction: 0.32}
control:
  end_time: 30
output:
  frames:
    every: 5
    tow_rotation: {lam_02: lam_01, lam_03: lam_04, lam_34: lam_33, lam_35: lam_36}
  histories: {every: 0.5}
