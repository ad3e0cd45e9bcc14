# expect: 12:63 missing required key 'axis'
afpform: 1
curves:
  turn: {x: [0, 10], y: [0, 1]}
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
  plate:
    mesh: {plate: {size: [100, 100], elements: [10, 10]}}
    section: {material: steel, thickness: 1.0}
  punch:
    rigid: {surface: {rectangle: {size: 200, h: 5}}, motion: {rotation: {curve: turn}}}
contacts:
  - {slave: plate, master: punch, friction: 0.2}
control: {end_time: 10}
