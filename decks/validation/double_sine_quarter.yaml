# Double Sine stamping, the quarter x >= 0, y >= 0 of double_sine.yaml (included) by its two
# mirror planes, at a quarter of the cost. Changed only: the plies cover 150 x 150 mm from
# the centre (75/74/76/75 elements a side, a node row on each mirror plane); mirror
# conditions (fix: xsymm, ysymm) on every ply; the tools cropped to the quarter and a 10 mm
# strip; a quarter of the blankholder's mass and force (0.0025 kg, 12.26 N); draw-in
# histories at the quarter's two edge midpoints. It gives up motions that break the symmetry.
# Compared with: the centre fibre on the die's centre section, as the full deck.
#   afpform run decks/validation/double_sine_quarter.yaml --out results/ds_quarter --threads 2
# Results: docs/validation.md, "Double Sine".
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
