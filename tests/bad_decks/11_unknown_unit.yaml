# expect: 4:47 'GPascal' is not a known unit
afpform: 1
materials:
  steel: {type: elastic, density: 7.85e-6, E: "210 GPascal", nu: 0.3}
parts:
  plate:
    mesh: {plate: {size: [100, 10], elements: [20, 2]}}
    section: {material: steel, thickness: 1.0}
control: {end_time: 10}
