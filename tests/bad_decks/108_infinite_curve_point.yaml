# expect: 4:31 expected a finite number, found inf
afpform: 1
curves:
  ramp: {x: [0, 1, 2], y: [0, 1e999, 1]}
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
  plate:
    mesh: {plate: {size: [100, 10], elements: [20, 2]}}
    section: {material: steel, thickness: 1.0}
control: {end_time: 10}
