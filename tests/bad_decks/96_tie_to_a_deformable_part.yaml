# expect: 12:29 'plate' is a deformable part; a tie must be a rigid part
afpform: 1
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
  plate:
    mesh: {plate: {size: [100, 100], elements: [10, 10]}}
    section: {material: steel, thickness: 1.0}
sets:
  edge: {part: plate, select: {edge: xmin}}
boundary:
  - {set: edge, tie: {tool: plate}}
control: {end_time: 10}
