afpform: 1
title: Neo-Hookean balloon inflated by gas mass inflow (tests/verification/test_fluid_cell.py)
curves:
  ramp: {x: [0, 10, 1000], y: [0, 1, 1]}
materials:
  film: {type: neo_hookean, density: 1.0e-6, mu: "1 MPa", bending_factor: 0.01}
parts:
  balloon:
    mesh: {sphere: {radius: 50, divisions: 10}}
    section: {material: film, thickness: 0.5}
fluid_cells:
  gas:
    boundary: [{part: balloon}]
    gas:
      law: isothermal
      temperature: 20 degC
      inflow: {rate: "1.2e-5 kg/ms", curve: ramp}
loads:
  damping: [{q: 0.5}]
control: {end_time: 150}
output:
  histories: {every: 1}
  frames: {every: 150}
  progress: false
