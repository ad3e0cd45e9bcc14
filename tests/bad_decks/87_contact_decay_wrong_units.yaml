# expect: 16:54 expected units of time/length (1/velocity, e.g. '0.5 s/m' or '2 ms/mm'), found '2 m/s' which is a velocity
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
    rigid: {surface: {rectangle: {size: 200, h: 5}}}
contacts:
  - slave: plate
    master: punch
    friction: {along: 0.2, static_ratio: 1.5, decay: "2 m/s"}
control: {end_time: 10}
