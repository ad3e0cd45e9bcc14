# expect: 11:3 punch needs exactly one of mesh, rigid, found none (a deformable part has mesh and section, a rigid part has
afpform: 1
curves:
  down: {x: [0, 10], y: [0, -1]}
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
  plate:
    mesh: {plate: {size: [100, 100], elements: [10, 10]}}
    section: {material: steel, thickness: 1.0}
  punch:
    hourglass: {type: viscous}
control: {end_time: 10}
