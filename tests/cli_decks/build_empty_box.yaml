# expect: 12:9 no nodes inside the box min [200, 0, 0] max [300, 10, 0]; the nodes span min [0, 0, 0] max [100, 10, 0]
# A box set that lies beyond the end of the plate: only the model builder can see it is empty.
afpform: 1
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
  plate:
    mesh: {plate: {size: [100, 10], elements: [10, 2]}}
    section: {material: steel, thickness: 1.0}
sets:
  root: {part: plate, select: {edge: xmin}}
  far: {select: {box: {min: [200, 0, 0], max: [300, 10, 0]}}}
boundary:
  - {set: root, fix: all}
  - {set: far, fix: [uz]}
control: {end_time: 1}
