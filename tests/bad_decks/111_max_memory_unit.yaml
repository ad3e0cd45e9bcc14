# expect: 9:55 expected a memory size: a number of GiB or a string such as '16 GiB'
afpform: 1
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
  plate:
    mesh: {plate: {size: [100, 10], elements: [20, 2]}}
    section: {material: steel, thickness: 1.0}
control: {end_time: 10, dt_floor: "1 us", max_memory: "16 gigs"}
