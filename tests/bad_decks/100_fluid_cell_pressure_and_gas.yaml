# expect: 13:5 give exactly one of pressure, gas in gas, found both 'pressure' and 'gas'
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
    gas: {law: isothermal}
control: {end_time: 10}
