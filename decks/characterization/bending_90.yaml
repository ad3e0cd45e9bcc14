# Characterization test 3 of the brief: Peirce cantilever, fibres across the strip (90 deg).
# A single tow (b = 6.35 mm, t = 0.23 mm) clamped at x = 0 overhangs by the measured overhang
# l: with the measured bending stiffness B = 4.95e-3 N*mm^2 and the weight per length
# F_l = g rho b t = 1.7093e-5 N/mm, B = F_l l^3 / 8 gives l = 13.23 mm. Gravity is ramped
# over 2000 ms with mass-proportional damping at 80 % of critical (q = 0.8 x 2.9e-2 /ms).
# The bending modulus across the fibres is the measured one, E_b = 12 B / (b t^3) =
# 7.69e-4 GPa (the material file carries the reference work's calibrated 7.19e-4 GPa).
# afpform post: the chord angle clamp-to-tip; the test's target is 41.5 deg.
afpform: 1
title: Cantilever bending 90 deg (brief test 3)
include: [../materials/t800-3900-2.yaml]
curves:
  gravity_ramp: {x: [0, 2000, 2500], y: [0, 1, 1]}
materials:
  t800_3900_2:
    bending: {E2: "7.69e-4 GPa"}             # measured
parts:
  tow:
    mesh: {plate: {size: [13.23, 6.35], elements: [13, 6]}}
    section: {material: t800_3900_2, thickness: 0.23, fibre_angle: 90}
sets:
  clamp: {part: tow, select: {edge: xmin}}
  tip: {part: tow, select: {edge: xmax}}
boundary:
  - {set: clamp, fix: all}
loads:
  gravity: {acceleration: [0, 0, "-9.81 m/s^2"], curve: gravity_ramp}
  damping: [{q: 2.32e-2}]
control: {end_time: 2500}
output:
  frames: {every: 250}
  histories: {every: 10}
test:
  type: bending
  clamp: clamp
  tip: tip
  length: 13.23
  width: 6.35
  thickness: 0.23
  experiment: {value: 41.5}
