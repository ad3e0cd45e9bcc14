# Hemisphere stamping, the quarter x >= 0, y >= 0 of hemisphere.yaml (included) by its two
# mirror planes, at a quarter of the cost. Changed only: the plies cover 150 x 150 mm from
# the punch axis (75/74/76/75 elements a side, a node row on each mirror plane); mirror
# conditions (fix: xsymm, ysymm) on every ply; a 1.25 kg blankholder; draw-in histories at
# the quarter's two edge midpoints. Energies and forces are the quarter's; mirror the frames
# in ParaView (Filters > Reflect, twice). It gives up motions that break the symmetry.
# Compared with: the trials' fibre-angle means and the taut-path draw-in, as the full deck.
#   afpform run decks/validation/hemisphere_quarter.yaml --out results/hemi_quarter --threads 2
# Results: docs/validation.md, "Hemisphere" and "Hemisphere: draw-in, energy, speed".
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
