# expect: 14:12 set 'top' is a node set, but a pressure load needs an element set
afpform: 1
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
  plate:
    mesh: {plate: {size: [100, 10], elements: [20, 2]}}
    section: {material: steel, thickness: 1.0}
control: {end_time: 10}
sets:
  top: {part: plate, select: {all: true}}
loads:
  pressure:
    - set: top
      value: "0.1 MPa"
