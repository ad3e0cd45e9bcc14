# expect: 7:3 the initial stable time step is 2.96e-151, below end_time / 1e+10 = 1e-10 (control.dt_floor: null): element 0 of part plate (material steel: density 1e-300
# A density of 1e-300 gives a stable step of 3e-151: a run of 1e151 steps, refused at the build.
afpform: 1
materials:
  steel: {type: elastic, density: 1.0e-300, E: 210, nu: 0.3}
parts:
  plate:
    mesh: {plate: {size: [100, 10], elements: [20, 2]}}
    section: {material: steel, thickness: 1.0}
control: {end_time: 1}
