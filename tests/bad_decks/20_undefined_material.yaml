# expect: 8:25 material 'stel' is not defined (did you mean 'steel'?)
afpform: 1
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
  plate:
    mesh: {plate: {size: [100, 10], elements: [20, 2]}}
    section: {material: stel, thickness: 1.0}
control: {end_time: 10}
