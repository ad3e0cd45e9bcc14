# expect: 4:61 nu must be < 0.5, found 0.5
afpform: 1
materials:
  rubber: {type: elastic, density: 1.1e-6, E: "10 MPa", nu: 0.5}
parts:
  plate:
    mesh: {plate: {size: [100, 10], elements: [20, 2]}}
    section: {material: rubber, thickness: 1.0}
control: {end_time: 10}
