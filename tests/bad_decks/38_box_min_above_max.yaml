# expect: 14:44 box max[2] = -2 is below min[2] = -1
afpform: 1
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
  plate:
    mesh: {plate: {size: [100, 10], elements: [20, 2]}}
    section: {material: steel, thickness: 1.0}
control: {end_time: 10}
sets:
  clamp:
    part: plate
    select:
      box: {min: [0, 0, -1], max: [10, 10, "-2 mm"]}
