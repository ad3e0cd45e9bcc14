# expect: 8:10 x[2] = 2 is not greater than x[1] = 4 (after x_scale 2)
afpform: 1
curves:
  ramp:
    points:
      - [0, 0]
      - [2, 1]
      - [1, 1]
    x_scale: 2
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
  plate:
    mesh: {plate: {size: [100, 10], elements: [20, 2]}}
    section: {material: steel, thickness: 1.0}
control: {end_time: 10}
