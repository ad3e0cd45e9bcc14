# expect: 7:66 'degrees_north' is not a known unit
afpform: 1
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
  plate:
    mesh: {plate: {size: [100, 10], elements: [20, 2], rotation: "30 degrees_north"}}
    section: {material: steel, thickness: 1.0}
control: {end_time: 10}
