# expect: 9:33 amplitude must be > 0, found -0.1
afpform: 1
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
  plate:
    mesh:
      plate: {size: [100, 100], elements: [10, 10]}
      imperfection: {amplitude: -0.1, wavelength: 20}
    section: {material: steel, thickness: 1.0}
control: {end_time: 10}
