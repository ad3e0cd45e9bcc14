# expect: 6:1 found character '\t' that cannot start any token
afpform: 1
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
	plate: {}
control: {end_time: 10}
