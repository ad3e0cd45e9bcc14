# One T800/3900-2 ply pulled across its fibres (a small version of the brief's
# matrix-direction tensile test). The fibres run along y, the pull along x.
# Expected: sigma_T = F / (b t) with t = t0 l0 / l follows the material's
# transverse curve up to its peak near eps_ln = 0.08, then the strain localises
# in one element row (fields eps2, rupture, status in the frames).
afpform: 1
title: AFP ply, transverse tension
include: [../materials/t800-3900-2.yaml]
curves:
  pull: {x: [0, 10, 160], y: [0, 0.105, 3.255]}     # 0.021 mm/ms after a smooth start
parts:
  ply:
    mesh: {plate: {size: [30, 18], elements: [10, 6]}}
    section: {material: t800_3900_2, thickness: 0.23, fibre_angle: 90}
sets:
  clamp: {part: ply, select: {edge: xmin}}
  grip: {part: ply, select: {edge: xmax}}
  middle: {kind: elements, part: ply, select: {box: {min: [12, 0, -1], max: [18, 18, 1]}}}
boundary:
  - {set: clamp, fix: all}
  - {set: grip, fix: [uy, uz, rx, ry, rz]}
  - {set: grip, prescribe: {dof: ux, type: displacement, curve: pull, scale: 1.0}}
loads:
  damping: [{q: 0.3}]
control: {end_time: 160}
output:
  frames: {every: 10}
  histories: {every: 1, elements: [{set: middle, fields: [eps2, stress_fibre, thickness]}]}
