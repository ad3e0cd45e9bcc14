# expect: 9:7 give exactly one of plate, sphere, file in mesh, found both 'plate' and 'file'
afpform: 1
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
  plate:
    mesh:
      plate: {size: [100, 10], elements: [20, 2]}
      file: {path: ../deck_fixtures/square.vtk}
    section: {material: steel, thickness: 1.0}
control: {end_time: 10}
