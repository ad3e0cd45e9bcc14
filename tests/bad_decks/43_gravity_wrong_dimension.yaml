# expect: 12:26 expected units of acceleration (e.g. m/s^2), found '-9.81 m/s' which is a velocity
afpform: 1
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
  plate:
    mesh: {plate: {size: [100, 10], elements: [20, 2]}}
    section: {material: steel, thickness: 1.0}
control: {end_time: 10}
loads:
  gravity:
    acceleration: [0, 0, "-9.81 m/s"]
