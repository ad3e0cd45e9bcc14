# expect: 13:15 fluid cell 'gas' has no deformable boundary
afpform: 1
materials:
  film: {type: neo_hookean, density: 1.0e-6, mu: 1.0e-3}
parts:
  bag:
    mesh: {sphere: {radius: 50, divisions: 4}}
    section: {material: film, thickness: 0.5}
  box:
    rigid: {surface: {rectangle: {size: 100, h: 10}}}
fluid_cells:
  gas:
    boundary: [{part: box}]
    pressure: {value: "1 kPa"}
control: {end_time: 10}
