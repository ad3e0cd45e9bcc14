# expect: 4:3 missing required key 'G12'
afpform: 1
materials:
  cfrp:
    type: orthotropic
    density: "1.55 g/cm^3"
    E1: "135 GPa"
    E2: "10 GPa"
    nu12: 0.3
parts:
  plate:
    mesh: {plate: {size: [100, 10], elements: [20, 2]}}
    section: {material: cfrp, thickness: 1.0}
control: {end_time: 10}
