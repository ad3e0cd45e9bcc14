# expect: 9:7 remove takes away all 100 elements of the mesh
afpform: 1
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
  plate:
    mesh:
      plate: {size: [100, 100], elements: [10, 10]}
      remove: [{min: [-1, -1, -1], max: [101, 101, 1]}]
    section: {material: steel, thickness: 1.0}
control: {end_time: 10}
