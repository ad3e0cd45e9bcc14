# expect: 14:5 'section' is not allowed in a rigid part: a rigid part has only 'rigid' (mesh, section, hourglass and damping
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
      surface: {rectangle: {size: 200, h: 5}}
    section: {material: steel, thickness: 1.0}
control: {end_time: 10}
