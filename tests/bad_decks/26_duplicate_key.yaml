# expect: 9:5 duplicate key 'E' (first given at line 7, column 5)
afpform: 1
materials:
  steel:
    type: elastic
    density: 7.85e-6
    E: 210
    nu: 0.3
    E: 200
parts:
  plate:
    mesh: {plate: {size: [100, 10], elements: [20, 2]}}
    section: {material: steel, thickness: 1.0}
control: {end_time: 10}
