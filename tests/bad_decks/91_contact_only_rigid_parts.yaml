# expect: 7:1 parts needs at least one deformable part (with mesh and section, or a laminate), found only rigid parts: punch
afpform: 1
curves:
  down: {x: [0, 10], y: [0, -1]}
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
  punch:
    rigid: {surface: {rectangle: {size: 200, h: 5}}}
control: {end_time: 10}
