# Cantilever steel plate under a slowly ramped tip load, damped to a static answer.
# Reference: beam theory w = P L^3 / (3 E I) + P L / (k G A) = -1.91e-2 mm (nu = 0).
afpform: 1
title: Cantilever plate under a tip load
units: {length: mm, time: ms, mass: kg}
curves:
  ramp: {x: [0, 20, 40], y: [0, 1, 1]}
materials:
  steel: {type: elastic, density: 7.85e-6, E: "210 GPa", nu: 0.0}
parts:
  plate:
    mesh: {plate: {size: [100, 10], elements: [20, 2]}}
    section: {material: steel, thickness: "1 mm"}
sets:
  root: {part: plate, select: {edge: xmin}}
  tip: {part: plate, select: {edge: xmax}}
boundary:
  - {set: root, fix: all}
loads:
  point: [{set: tip, force: [0, 0, "-3.333e-3 N"], curve: ramp}]   # 3 tip nodes: -10 mN in all
  damping: [{q: "1.0 1/ms"}]        # about critical for the first mode (omega_1 = 0.53 rad/ms)
control: {end_time: 40}
output:
  frames: {every: 4.0}
  histories: {every: 0.2, nodes: [{set: tip, fields: [displacement]}]}
