# Double Sine stamping, the quarter x >= 0, y >= 0 of double_sine.yaml by its two mirror planes
# (the tools, z = A (cos kx + cos ky) about the crest, and the laminate are mirror symmetric).
#
# Everything (tools, laminate, contacts, process, output) is double_sine.yaml's (included; read
# its header and hemisphere.yaml's); this deck changes only what the symmetry needs:
# - the plies cover 150 x 150 mm from the crest, with 75, 74, 76 and 75 elements a side
#   (2.0, 2.027, 1.974, 2.0 mm: every ply needs a node row on each mirror plane, so the
#   spacings differ as in the full deck but the rows at x = 0 and y = 0 are common to all
#   plies; adjacent plies share only the node at the crest);
# - mirror conditions on the planes x = 0 (fix: xsymm, i.e. ux, ry, rz) and y = 0 (ysymm:
#   uy, rx, rz) for every ply; the mirror edges are no free edges for the draw-in field;
# - the tools are cropped to the quarter and a 10 mm strip past the mirror planes (the
#   blankholder is carried and pressed as in the full deck, with a quarter of its mass and
#   force: 0.0025 kg, 12.26 N);
# - draw-in histories at the two edge midpoints of the quarter (x = 150, y = 0 and x = 0,
#   y = 150); the full deck's x- and y- edges are their mirror images.
# Energies, reactions and the tool forces are those of the quarter (a quarter of the full
# model's); frames hold the quarter (mirror it in ParaView: Filters > Reflect, twice).
#
# What the quarter gives up: motions that break the symmetry (a drift of the whole blank,
# wrinkle patterns that are not mirror symmetric). Why it exists: it costs a quarter of the
# full deck, which makes the 2 mm run fit on this 2-core machine (docs/validation.md,
# "Quarter model").
afpform: 1
title: Double Sine stamping, quarter model by symmetry, 4 plies 0/0/0/0 (brief validation)
include: [double_sine.yaml]
parts:
  ply1: {mesh: {plate: {size: [150, 150], elements: [75, 75], origin: [0, 0, 25.525]}}}
  ply2: {mesh: {plate: {size: [150, 150], elements: [74, 74], origin: [0, 0, 26.025]}}}
  ply3: {mesh: {plate: {size: [150, 150], elements: [76, 76], origin: [0, 0, 26.525]}}}
  ply4: {mesh: {plate: {size: [150, 150], elements: [75, 75], origin: [0, 0, 27.025]}}}
  # the tools' quarter (and a 10 mm strip past the mirror planes): at 10 mm shells the whole
  # tools' search took 18 % of the run
  punch: {rigid: {crop: {min: [-10, -10, -100], max: [200, 200, 200]}}}
  die: {rigid: {crop: {min: [-10, -10, -100], max: [200, 200, 200]}}}
  # a quarter of the full deck's ring and of its pressing force
  blankholder: {rigid: {crop: {min: [-10, -10, -100], max: [200, 200, 200]}, mass: 0.0025 kg,
                        force: [0, 0, -12.2625 N]}}
sets:
  top_xmin: null
  top_ymin: null
  # 5.5 mm from the mirror plane at the edge midpoints of the top ply (half the full deck's)
  top_xmax: {part: ply4, select: {box: {min: [149.5, -0.5, -100], max: [150.5, 5.5, 100]}}}
  top_ymax: {part: ply4, select: {box: {min: [-0.5, 149.5, -100], max: [5.5, 150.5, 100]}}}
  # the mirror planes, the nodes of all plies on them
  mirror_x: {select: {plane: {point: [0, 0, 0], normal: [1, 0, 0]}}}
  mirror_y: {select: {plane: {point: [0, 0, 0], normal: [0, 1, 0]}}}
boundary:
  - {set: mirror_x, fix: xsymm}
  - {set: mirror_y, fix: ysymm}
output:
  histories:
    every: 1
    nodes:
      - {set: top_xmax, fields: [displacement, draw_in]}
      - {set: top_ymax, fields: [displacement, draw_in]}
