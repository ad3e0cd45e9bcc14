# expect: 12:40 expected units of temperature (e.g. K, degC), found '300 kg' which is a mass
afpform: 1
materials:
  film: {type: neo_hookean, density: 1.0e-6, mu: 1.0e-3}
parts:
  bag:
    mesh: {sphere: {radius: 50, divisions: 4}}
    section: {material: film, thickness: 0.5}
fluid_cells:
  gas:
    boundary: [{part: bag}]
    gas: {law: adiabatic, temperature: 300 kg}
control: {end_time: 10}
