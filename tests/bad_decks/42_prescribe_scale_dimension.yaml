# expect: 16:62 expected units of rate (e.g. 1/s, 1/ms), found '5 mm/s' which is a velocity
afpform: 1
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
  plate:
    mesh: {plate: {size: [100, 10], elements: [20, 2]}}
    section: {material: steel, thickness: 1.0}
control: {end_time: 10}
curves:
  ramp: {x: [0, 10], y: [0, 1]}
sets:
  tip: {part: plate, select: {edge: xmax}}
boundary:
  - set: tip
    prescribe: {dof: rz, type: velocity, curve: ramp, scale: "5 mm/s"}
