# expect: 12:74 curve 'fast' is not defined
afpform: 1
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
  plate:
    mesh: {plate: {size: [100, 100], elements: [10, 10]}}
    section: {material: steel, thickness: 1.0}
  punch:
    rigid: {surface: {rectangle: {size: 200, h: 5}}}
contacts:
  - {slave: plate, master: punch, friction: {along: 0.2, velocity_curve: fast}}
control: {end_time: 10}
