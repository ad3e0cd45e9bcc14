# expect: 8:20 mesh file not found: 'meshes/no_such_mesh.msh'
afpform: 1
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
  plate:
    mesh:
      file: {path: meshes/no_such_mesh.msh}
    section: {material: steel, thickness: 1.0}
control: {end_time: 10}
