# The brief's friction sled, short version: a 10 x 10 mm T800/3900-2 ply (1 mm shells)
# pressed onto a rigid plane (50 x 14 mm, 5 mm facets, so nodes cross facet edges) by
# 7.848e-4 N/mm^2, then pulled along its fibres at 0.16 mm/ms.
# Expected: reaction/pull/force x divided by the contact normal force = mu (0.88 here);
# the normal force is p A = 7.848e-2 N = 7.848e-5 kN.
afpform: 1
title: Friction sled, mu = 0.88 (the ply 0 / ply 90 value) against a rigid plane
include: [../materials/t800-3900-2.yaml]
curves:
  press: {x: [0, 5], y: [0, 1]}
  pull: {x: [0, 6, 7, 40], y: [0, 0, 0.16, 0.16]}       # velocity [mm/ms]
parts:
  sled:
    mesh: {plate: {size: [10, 10], elements: [10, 10], origin: [-20, -5, 0.115]}}
    section: {material: t800_3900_2, thickness: 0.23}
  plane:
    rigid:
      surface: {rectangle: {size: [50, 14], h: 5}}
sets:
  sled_nodes: {part: sled, select: {all: true}}
  sled_shells: {kind: elements, part: sled, select: {all: true}}
boundary:
  - {set: sled_nodes, prescribe: {dof: ux, type: velocity, curve: pull, scale: 1.0}}
  - {set: sled_nodes, fix: [uy, rx, ry, rz]}
loads:
  pressure: [{set: sled_shells, value: "-7.848e-4 MPa", curve: press}]
contacts:
  - {slave: sled, master: plane, friction: 0.88}
control: {end_time: 40}
output:
  frames: {every: 5}
  histories: {every: 0.5}
