# expect: 7:3 the initial stable time step is 0.00083, below control.dt_floor = 0.01: element 0 of part plate (material steel: density 7.85e-06
# The steel plate's step (8e-4 ms) is below the deck's own floor of 0.01 ms.
afpform: 1
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
  plate:
    mesh: {plate: {size: [100, 10], elements: [20, 2]}}
    section: {material: steel, thickness: 1.0}
control: {end_time: 1, dt_floor: 0.01}
