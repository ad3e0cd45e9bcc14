# expect: 7:47 expected a list [nx, ny] of two integers >= 1, found string '20x2'
afpform: 1
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
  plate:
    mesh: {plate: {size: [100, 10], elements: 20x2}}
    section: {material: steel, thickness: 1.0}
control: {end_time: 10}
