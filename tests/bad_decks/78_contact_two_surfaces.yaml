# expect: 15:9 give exactly one of rectangle, hemisphere_punch, die, annular_blankholder, double_sine, double_sine_die,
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
    rigid:
      surface:
        rectangle: {size: 200, h: 5}
        die: {cavity_radius: 50, die_radius: 5, outer_size: 200, h: 5}
control: {end_time: 10}
