# expect: 8:5 unknown key 'Nu' (did you mean 'nu'?)
afpform: 1
materials:
  steel:
    type: elastic
    density: 7.85e-6
    E: 210
    Nu: 0.3
parts:
  plate:
    mesh: {plate: {size: [100, 10], elements: [20, 2]}}
    section: {material: steel, thickness: 1.0}
control: {end_time: 10}
