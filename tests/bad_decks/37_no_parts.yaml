# expect: 5:1 parts needs at least one part
afpform: 1
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts: {}
control: {end_time: 10}
