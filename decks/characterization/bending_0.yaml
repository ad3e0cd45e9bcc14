# Characterization test 3 of the brief: Peirce cantilever, fibres along the strip (0 deg).
# A single tow (b = 6.35 mm, t = 0.23 mm) clamped at x = 0 overhangs by the measured overhang
# l: with the measured bending stiffness B = 11.06 N*mm^2 and the weight per length
# F_l = g rho b t = 1.7093e-5 N/mm, B = F_l l^3 / 8 gives l = 172.96 mm. Gravity is ramped
# over 5000 ms with mass-proportional damping at 80 % of critical (q = 0.8 x 6.056e-3 /ms).
# The bending modulus is the measured one, E_b = 12 B / (b t^3) = 1.718 GPa (the material
# file carries the reference work's calibrated 1.727 GPa).
# Membrane hourglass 0.5 (10x the default 0.05): a tow two shells wide, whose halves can tilt
# about the fibre axis for almost nothing (the 90 deg bending modulus is 2400x below the 0 deg
# one), otherwise trades its bending for the soft in-plane hourglass mode of the halves (their
# in-plane bending along the fibres, 1e4x softer than E1 at 0.05): with 0.05 the settled tow
# folded at the clamp 280 ms after the ramp, to 82 deg at 6000 ms. 0.5, 5 and 430 (the physical
# in-plane bending of a half-tow) all hold 41.4504 deg to the end (docs/characterization.md).
# afpform post: the chord angle clamp-to-tip; the test's target is 41.5 deg.
afpform: 1
title: Cantilever bending 0 deg (brief test 3)
include: [../materials/t800-3900-2.yaml]
curves:
  gravity_ramp: {x: [0, 5000, 6000], y: [0, 1, 1]}
materials:
  t800_3900_2:
    bending: {E1: "1.718 GPa"}               # measured
parts:
  tow:
    mesh: {plate: {size: [172.96, 6.35], elements: [35, 2]}}
    section: {material: t800_3900_2, thickness: 0.23, fibre_angle: 0}
    hourglass: {membrane: 0.5}               # see the header
sets:
  clamp: {part: tow, select: {edge: xmin}}
  tip: {part: tow, select: {edge: xmax}}
boundary:
  - {set: clamp, fix: all}
loads:
  gravity: {acceleration: [0, 0, "-9.81 m/s^2"], curve: gravity_ramp}
  damping: [{q: 4.845e-3}]
control: {end_time: 6000}
output:
  frames: {every: 500}
  histories: {every: 20}
test:
  type: bending
  clamp: clamp
  tip: tip
  length: 172.96
  width: 6.35
  thickness: 0.23
  experiment: {value: 41.5}
