# Characterization test 2 of the brief: tensile test in the matrix direction.
# A 4-layer T800/3900-2 laminate (0.87 mm, one shell layer) 200 mm wide with 30 mm free
# length, 5 mm shells; the bottom edge fixed, the top edge pulled at 0.21 mm/ms to 10.5 mm
# (eps_ln = 0.3, 52 ms). The fibres run across the pull (fibre_angle 90 to the pull along x).
# afpform post: sigma_T = F / (b t), t = t0 l0 / l, versus eps_ln = ln((l0 + d) / l0), with
# the brief's calibrated transverse curve as the experiment. The strain localises in one
# element row after the peak (fields eps2, rupture, status in the frames).
afpform: 1
title: Tensile test, matrix direction (brief test 2)
include: [../materials/t800-3900-2.yaml]
curves:
  # displacement [mm]: the speed ramps up to 0.21 mm/ms over 4 ms (d = 0.21 t^2 / 8), then
  # constant to 10.5 mm at 52 ms (a jump in speed rang through the first 3 % of strain)
  pull: {x: [0, 1, 2, 3, 4, 52], y: [0, 0.02625, 0.105, 0.23625, 0.42, 10.5]}
parts:
  strip:
    mesh: {plate: {size: [30, 200], elements: [6, 40]}}
    section: {material: t800_3900_2, thickness: 0.87, fibre_angle: 90}
sets:
  clamp: {part: strip, select: {edge: xmin}}
  grip: {part: strip, select: {edge: xmax}}
boundary:
  - {set: clamp, fix: all}
  - {set: grip, fix: [uy, uz, rx, ry, rz]}
  - {set: grip, prescribe: {dof: ux, type: displacement, curve: pull, scale: 1.0}}
loads:
  damping: [{q: 0.3}]
control: {end_time: 52}
output:
  frames: {every: 5}
  histories: {every: 0.25}
test:
  type: tensile
  set: grip
  direction: x
  length: 30
  width: 200
  thickness: 0.87
  experiment:
    table:
      x: [0, 0.02, 0.04, 0.06, 0.08, 0.10, 0.15, 0.20, 0.30]
      y: [0, 2.1e-5, 3.1e-5, 3.7e-5, 3.8e-5, 3.7e-5, 3.1e-5, 2.7e-5, 2.5e-5]
