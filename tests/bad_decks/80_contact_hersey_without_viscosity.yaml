# expect: 14:72 a Hersey-number curve needs 'viscosity'
afpform: 1
curves:
  stribeck: {x: [0, 1e-3, 1], y: [1, 0.5, 2]}
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
  plate:
    mesh: {plate: {size: [100, 100], elements: [10, 10]}}
    section: {material: steel, thickness: 1.0}
  punch:
    rigid: {surface: {rectangle: {size: 200, h: 5}}}
contacts:
  - {slave: plate, master: punch, friction: {along: 0.2, hersey_curve: stribeck}}
control: {end_time: 10}
