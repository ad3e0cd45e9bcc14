# expect: 8:37 the model would need about
# A plate of 10^10 shells: refused by the memory estimate before anything is allocated.
afpform: 1
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
  plate:
    mesh: {plate: {size: [100, 10], elements: [100000, 100000]}}
    section: {material: steel, thickness: 1.0}
control: {end_time: 1}
