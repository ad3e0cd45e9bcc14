# Two T800/3900-2 plies laid on each other (tack 1.0e-2 MPa, the brief's value), then the
# top ply is lifted off slowly. Expected: the normal force of the pair falls to
# -tack x area = -1.0e-2 MPa x 36 mm^2 = -0.36 N = -3.6e-4 kN before the bond breaks.
afpform: 1
title: Tack between two plies, lifted apart
include: [../materials/t800-3900-2.yaml]
curves:
  lift: {x: [0, 1000], y: [2.0e-4, 2.0e-4]}       # velocity [mm/ms]
parts:
  bottom:
    mesh: {plate: {size: [6, 6], elements: [6, 6]}}
    section: {material: t800_3900_2, thickness: 0.23}
  top:
    mesh: {plate: {size: [6, 6], elements: [6, 6], origin: [0, 0, 0.22999]}}
    section: {material: t800_3900_2, thickness: 0.23}
sets:
  base: {part: bottom, select: {all: true}}
  grip: {part: top, select: {all: true}}
boundary:
  - {set: base, fix: all}
  - {set: grip, fix: [ux, uy, rx, ry, rz]}
  - {set: grip, prescribe: {dof: uz, type: velocity, curve: lift}}
contacts:
  - {slave: top, master: bottom, friction: {along: 1.37, across: 0.88}, tack: "1.0e-2 MPa"}
control: {end_time: 0.6}
output:
  frames: {every: 0.1}
  histories: {every: 0.002}
