# Hemisphere stamping, the quarter x >= 0, y >= 0 of hemisphere.yaml by its two mirror planes.
#
# Everything (tools, laminate, contacts, process, output) is hemisphere.yaml's (included; read
# its header); this deck changes only what the symmetry needs:
# - the plies cover 150 x 150 mm from the punch axis, with 75, 74, 76 and 75 elements a side
#   (2.0, 2.027, 1.974, 2.0 mm: every ply needs a node row on each mirror plane, so the
#   spacings differ as in the full deck but the rows at x = 0 and y = 0 are common to all
#   plies; adjacent plies share only the node at the pole);
# - mirror conditions on the planes x = 0 (fix: xsymm, i.e. ux, ry, rz) and y = 0 (ysymm:
#   uy, rx, rz) for every ply; the mirror edges are no free edges for the draw-in field;
# - the blankholder weighs a quarter of the full deck's 5 kg: 1.25 kg on a quarter of the
#   flange (the ring and the tools stay whole: only the quarter of them the laminate
#   touches does any work);
# - draw-in histories at the two edge midpoints of the quarter (x = 150, y = 0 and x = 0,
#   y = 150); the full deck's x- and y- edges are their mirror images.
# Energies, reactions and the tool forces are those of the quarter (a quarter of the full
# model's); frames hold the quarter (mirror it in ParaView: Filters > Reflect, twice).
#
# What the quarter gives up: motions that break the symmetry (a drift of the whole blank
# along the fibres, seen on the full deck at G x 2 and x 3 on 5 mm shells; wrinkle patterns
# that are not mirror symmetric). Why it exists: it costs a quarter of the full deck, which
# makes the 2 mm run, the half-speed run and the 1.5 mm mesh-independence run fit on this
# 2-core machine (docs/validation.md, "Quarter model").
afpform: 1
title: Hemisphere stamping, quarter model by symmetry, 4 plies 0/0/0/0 (brief validation)
include: [hemisphere.yaml]
parts:
  ply1: {mesh: {plate: {size: [150, 150], elements: [75, 75], origin: [0, 0, 0.125]}}}
  ply2: {mesh: {plate: {size: [150, 150], elements: [74, 74], origin: [0, 0, 0.625]}}}
  ply3: {mesh: {plate: {size: [150, 150], elements: [76, 76], origin: [0, 0, 1.125]}}}
  ply4: {mesh: {plate: {size: [150, 150], elements: [75, 75], origin: [0, 0, 1.625]}}}
  blankholder: {rigid: {mass: 1.25 kg}}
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
