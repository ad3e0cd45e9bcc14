# expect: 9:41 box max[0] = -1 is below min[0] = 50
afpform: 1
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
  plate:
    mesh:
      plate: {size: [100, 100], elements: [10, 10]}
      remove: [{min: [50, 0, -1], max: [-1, 101, 1]}]
    section: {material: steel, thickness: 1.0}
control: {end_time: 10}
