# expect: 14:5 give exactly one of x, points, csv in ramp, found both 'x' and 'points'
afpform: 1
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
  plate:
    mesh: {plate: {size: [100, 10], elements: [20, 2]}}
    section: {material: steel, thickness: 1.0}
control: {end_time: 10}
curves:
  ramp:
    x: [0, 1]
    y: [0, 1]
    points: [[0, 0], [1, 1]]
