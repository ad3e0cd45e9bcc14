# expect: 10:7 unknown key 'thicknes' (did you mean 'thickness'?); allowed keys: material, thickness, fibre_angle, fibre_reference, shear_factor
afpform: 1
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
  plate:
    mesh: {plate: {size: [100, 10], elements: [20, 2]}}
    section:
      material: steel
      thicknes: 1.0
control: {end_time: 10}
