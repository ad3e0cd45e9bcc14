# expect: 14:62 die outer_size = 100 must exceed 2 (cavity_radius + die_radius) = 120
afpform: 1
curves:
  down: {x: [0, 10], y: [0, -1]}
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
  plate:
    mesh: {plate: {size: [100, 100], elements: [10, 10]}}
    section: {material: steel, thickness: 1.0}
  die:
    rigid:
      surface:
        die: {cavity_radius: 50, die_radius: 10, outer_size: 100, h: 5}
control: {end_time: 10}
