# expect: 6:5 x and y must have the same length: x has 3 values, y has 2
afpform: 1
curves:
  ramp:
    x: [0, 5, 10]
    y: [0, 1]
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
  plate:
    mesh: {plate: {size: [100, 10], elements: [20, 2]}}
    section: {material: steel, thickness: 1.0}
control: {end_time: 10}
