# expect: 4:47 expected units of stress (e.g. GPa, MPa, psi), found '5 mm' which is a length
afpform: 1
materials:
  steel: {type: elastic, density: 7.85e-6, E: "5 mm", nu: 0.3}
parts:
  plate:
    mesh: {plate: {size: [100, 10], elements: [20, 2]}}
    section: {material: steel, thickness: 1.0}
control: {end_time: 10}
