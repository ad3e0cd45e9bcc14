# Characterization test 4 of the brief: the picture frame test (PFT). A square hinged frame
# of edge 200 mm, its diagonal vertical, the top hinge pulled up 0.08 mm/ms to 80 mm
# (1000 ms); four rigid bars turn about their hinges (curve 'turn' = pi/4 - a, with
# cos a = (sqrt(2) L + d) / (2 L), sampled every mm: d = linspace(0, 80, 81), t = d / 0.08).
# Specimen: one 0.956 mm shell layer for the 4-layer laminate, 5 mm shells, fibres along the
# bottom-right / top-left bars, clamped to the bars (tie along: all, slopes held), fibre-
# spacing compression 2e-5 GPa, shear viscosity 5e-3 MPa*s, imperfection 0.05 mm, mass
# scaled to a 3e-3 ms step.
# Compared with: the brief's machine force F_m(d) polynomials (N, scaled to kN); afpform post
# gives F_m = dW/dd (the virtual work of the ties) and the frame shear angle.
#   afpform run decks/characterization/picture_frame.yaml --out results/pf && afpform post results/pf
# The clamps, the compression modulus and the viscosity: docs/characterization.md, "Picture
# frame"; current results: docs/validation.md, "Characterization tests".
afpform: 1
title: Picture frame test (brief test 4)
include: [../materials/t800-3900-2.yaml]
curves:
  turn: {x: [0, 12.5, 25, 37.5, 50, 62.5, 75, 87.5, 100, 112.5, 125, 137.5, 150, 162.5, 175, 187.5, 200, 212.5, 225, 237.5, 250, 262.5, 275, 287.5, 300, 312.5, 325, 337.5, 350, 362.5, 375, 387.5, 400, 412.5, 425, 437.5, 450, 462.5, 475, 487.5, 500, 512.5, 525, 537.5, 550, 562.5, 575, 587.5, 600, 612.5, 625, 637.5, 650, 662.5, 675, 687.5, 700, 712.5, 725, 737.5, 750, 762.5, 775, 787.5, 800, 812.5, 825, 837.5, 850, 862.5, 875, 887.5, 900, 912.5, 925, 937.5, 950, 962.5, 975, 987.5, 1000], y: [0, 0.00354181, 0.00709631, 0.0106637, 0.0142441, 0.0178377, 0.0214448, 0.0250655, 0.0287, 0.0323486, 0.0360115, 0.0396888, 0.0433808, 0.0470878, 0.0508099, 0.0545474, 0.0583006, 0.0620696, 0.0658548, 0.0696565, 0.0734748, 0.0773101, 0.0811627, 0.0850328, 0.0889208, 0.0928269, 0.0967515, 0.100695, 0.104657, 0.10864, 0.112641, 0.116663, 0.120706, 0.12477, 0.128855, 0.132961, 0.13709, 0.141242, 0.145417, 0.149615, 0.153837, 0.158084, 0.162355, 0.166653, 0.170976, 0.175326, 0.179703, 0.184109, 0.188542, 0.193005, 0.197497, 0.20202, 0.206575, 0.211161, 0.21578, 0.220432, 0.225119, 0.229841, 0.234599, 0.239395, 0.244229, 0.249101, 0.254015, 0.258969, 0.263966, 0.269007, 0.274093, 0.279226, 0.284407, 0.289637, 0.294918, 0.300252, 0.30564, 0.311085, 0.316589, 0.322152, 0.327779, 0.33347, 0.339229, 0.345058, 0.35096]}
  lift: {x: [0, 1000], y: [0, 80]}
materials:
  t800_3900_2:
    shear: {viscosity: {model: constant, eta: "5e-3 MPa*s"}}    # the brief: 1e-3 (see the header)
    transverse: {compression_modulus: "2e-5 GPa"}
parts:
  specimen:
    mesh:
      plate: {size: [200, 200], elements: [40, 40], rotation: 45}
      # Tried and left out (docs/characterization.md): cutting the corners at the hinges
      # (remove: boxes of 30 mm about each hinge) localised the shear at the bottom hinge with
      # the earlier fibre-only ties; not tried with the clamps.
      imperfection: {amplitude: 0.05, wavelength: 20}
    section: {material: t800_3900_2, thickness: 0.956, fibre_angle: 0}   # along the plate x: the bottom-right bar
  bar_br:
    rigid: {surface: {rectangle: {size: 2, h: 2, origin: [0, 0, -10]}}, centre: [0, 0, 0],
            motion: {rotation: {axis: [0, 0, 1], curve: turn}}}
  bar_bl:
    rigid: {surface: {rectangle: {size: 2, h: 2, origin: [0, 0, -10]}}, centre: [0, 0, 0],
            motion: {rotation: {axis: [0, 0, -1], curve: turn}}}
  bar_tr:
    rigid: {surface: {rectangle: {size: 2, h: 2, origin: [0, 282.842712, -10]}}, centre: [0, 282.842712, 0],
            motion: {uy: {curve: lift}, rotation: {axis: [0, 0, -1], curve: turn}}}
  bar_tl:
    rigid: {surface: {rectangle: {size: 2, h: 2, origin: [0, 282.842712, -10]}}, centre: [0, 282.842712, 0],
            motion: {uy: {curve: lift}, rotation: {axis: [0, 0, 1], curve: turn}}}
sets:
  edge_br: {part: specimen, select: {edge: ymin}}
  edge_bl: {part: specimen, select: {edge: xmin}}
  edge_tr: {part: specimen, select: {edge: xmax}}
  edge_tl: {part: specimen, select: {edge: ymax}}
  middle: {kind: elements, part: specimen, select: {box: {min: [-20, 121, -5], max: [20, 161, 5]}}}
  edges: {part: specimen, select: {boundary: true}}
boundary:
  - {set: edge_br, tie: {tool: bar_br, along: all}}
  - {set: edge_bl, tie: {tool: bar_bl, along: all}}
  - {set: edge_tr, tie: {tool: bar_tr, along: all}}
  - {set: edge_tl, tie: {tool: bar_tl, along: all}}
  - {set: edges, fix: [rx, ry]}          # the clamps hold the slope
control: {end_time: 1000, mass_scaling: {dt_min: 3.0e-3}}
output:
  frames: {every: 50}
  histories: {every: 5, elements: [{set: middle, fields: [shear_angle, eps2]}]}
test:
  type: picture_frame
  tool: bar_tr
  length: 200
  width: 200
  thickness: 0.956
  experiment:
    scale: 1.0e-3                     # N -> kN
    polynomial:
      - {upto: 5, coefficients: [0.968, 4.348, -3.444, 1.409, -0.299, 3.150e-2, -1.301e-3]}
      - {coefficients: [2.532, 0.356, -0.024, 8.023e-4, -1.443e-5, 1.327e-7, -5.000e-10]}
