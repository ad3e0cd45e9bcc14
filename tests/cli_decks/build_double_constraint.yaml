# expect: 17:5 ux of node 0 is already constrained by boundary item 0
# Two boundary items constrain the same DOF (the corner node is in both sets).
afpform: 1
curves:
  pull: {x: [0, 1], y: [0, 1]}
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
  plate:
    mesh: {plate: {size: [100, 10], elements: [20, 2]}}
    section: {material: steel, thickness: 1.0}
sets:
  root: {part: plate, select: {edge: xmin}}
  corner: {part: plate, select: {box: {min: [-1, -1, -1], max: [1, 1, 1]}}}
boundary:
  - {set: root, fix: all}
  - {set: corner, prescribe: {dof: ux, type: velocity, curve: pull}}
control: {end_time: 10}
