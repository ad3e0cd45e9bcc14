# expect: 8:54 tows need an afp_ud material; 'steel' is not one
afpform: 1
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210.0, nu: 0.3}
parts:
  plate:
    mesh: {plate: {size: [100, 10], elements: [20, 2]}}
    section: {material: steel, thickness: 1.0, tows: {width: 6.35}}
control: {end_time: 10}
