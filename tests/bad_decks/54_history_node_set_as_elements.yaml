# expect: 14:22 set 'tip' is a node set, but an output.histories.elements entry needs an element set
afpform: 1
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
  plate:
    mesh: {plate: {size: [100, 10], elements: [20, 2]}}
    section: {material: steel, thickness: 1.0}
control: {end_time: 10}
sets:
  tip: {part: plate, select: {edge: xmax}}
output:
  histories:
    elements: [{set: tip, fields: [stress]}]
