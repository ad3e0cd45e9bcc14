# expect: 4:35 expected a finite number, found nan
afpform: 1
materials:
  steel: {type: elastic, density: .nan, E: .inf, nu: 0.3}
parts:
  plate:
    mesh: {plate: {size: [100, 10], elements: [20, 2]}}
    section: {material: steel, thickness: 1.0}
control: {end_time: 10}
