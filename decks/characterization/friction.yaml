# Characterization test 1 of the brief: the friction sled.
# A 10 x 10 mm T800/3900-2 ply (1 mm shells) on a rigid plane of 50 x 14 mm (5 mm facets:
# the sled's nodes cross facet edges as in the test). The sled pressure ramps from 0 to
# 7.848e-4 N/mm^2 over 90 ms; sliding starts at 100 ms at 0.16 mm/ms for 38.4 mm (340 ms).
# afpform post: mu = |friction force| / normal force versus slide distance; it must be the
# input mu (set the pair's coefficient, e.g. --set contacts.0.friction=1.37; the brief's
# pairs run from 0.22 to 1.68). Sliding is along the sled's fibres (fibre_angle 0); for the
# "90" pairs rotate the fibres: --set parts.sled.section.fibre_angle=90.
afpform: 1
title: Friction sled (brief test 1)
include: [../materials/t800-3900-2.yaml]
curves:
  press: {x: [0, 90], y: [0, 1]}
  pull: {x: [0, 100, 101, 340], y: [0, 0, 0.16, 0.16]}      # velocity [mm/ms]
parts:
  sled:
    mesh: {plate: {size: [10, 10], elements: [10, 10], origin: [-25, -5, 0.115]}}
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
control: {end_time: 340}
output:
  frames: {every: 20}
  histories: {every: 1}
test:
  type: friction
  contact: sled-plane
  set: sled_nodes
  experiment: {value: 0.88}
