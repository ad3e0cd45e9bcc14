# expect: 13:25 selective mass scaling does not work with fluid cells: remove one or the other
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
    pressure: {value: "1 kPa"}
control: {end_time: 10, selective_mass_scaling: {beta: 1}}
