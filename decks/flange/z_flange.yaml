# Curved Z-flange formed by an inflating bladder (brief, last section): 36 plies
# [0/+45/-45/0]9 of T800/3900-2, 0.178 mm each (6.4 mm), 76.2 x 76.2 mm, on the subscale
# tool (radius 254 mm at the bottom, 285.8 mm at the top), pressed by a bladder fed with air
# at 65.6 C until the regulator closes at 2.5 psi. Other pressures:
#   afpform run z_flange.yaml --set 'fluid_cells.bladder.gas.inflow.max_pressure=1.0 psi'
#
# Choices where the brief is silent (docs/flange.md):
# - Orientation: the brief's bladder sits under the laminate and presses it up onto the
#   tool; here the same set-up is turned over (tool below, bladder above, gravity down).
#   The laminate lies flat on the top flange and overhangs inward; the bladder presses the
#   overhang down over the upper radius, the 45 deg web and the lower radius onto the bottom
#   flange (a Z).
# - Tool: web height 31.75 mm (45 deg web), fillets 6.35 mm, top flange 30 mm (the corners
#   of the flat 76.2 mm laminate reach r = 313.5 mm), bottom flange 50 mm, 30 deg of arc.
# - Laminate placement: x = 235 to 311.2 mm, 25.4 mm on the top flange, so the 50.8 mm
#   overhang reaches over the web to the lower radius. Centred on the web instead (10 mm
#   further in, its end 16 mm onto the bottom flange) the overhang, swung down about the
#   upper radius, lands its end on the bottom flange 4.2 mm short of the path along the tool
#   and props itself there; the stack then buckled at its inner corners (docs/flange.md).
# - 0 deg = radial (across the bend lines); the plies' meshes are one common mesh with
#   per-ply fibre angles (the brief: plies meshed along their own fibres bent too
#   stiffly); mesh_along_fibres: true gives the other choice.
# - Bladder: a 0.3 mm neo-Hookean sheet (mu = 2 MPa), tented from over the bottom flange
#   up over the laminate and sealed to the tool all round (1 mm above it; make_bladders.py),
#   its edge held, fed from a 1 l reservoir (an open fluid cell:
#   the gas volume is 1 l plus what the sheet sweeps). Bladder/ply friction 1.63, bladder/
#   tool 0.32 (brief, thick bladder); ply/tool 0.22 (PTFE foil); ply/ply 1.37/1.14 with tack.
# - E1 2.5 GPa, fibre compression 0.25 GPa, transverse compression 0.1 GPa as in the
#   stamping decks (decks/validation/hemisphere.yaml: inertia and step size).
# - Contacts: every ply touches the tool and the bladder (laminates.lam.ply_contacts), so
#   ply ends that slide out of the stack over the radii stay between tool and bladder; the
#   ply-bladder and bladder-top-ply passes are one-way (two_way: false). Neighbour plies are
#   two-way: with one-way pairs (the L deck's, half the cost) a lower ply's corner, which is
#   not checked against the ply above, rose through it at the stack's inner corners, where
#   plies slide a few mm past each other, and was launched (the run stopped at 23-27 ms).
# - Mass-proportional damping q = 0.3 /ms on every part (loads.damping): the 36-ply overhang
#   falls under the bladder and would still ring at the end (kinetic energy 12 % of the
#   internal energy at 30 ms without it, 0.2 % with it; docs/flange.md compares the two).
# - 4 mm shells (19 x 19 per ply, 12 996 shells) and 30 ms: the pressure is reached at about
#   22.5 ms and held; about 8 min on one thread (docs/flange.md).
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
