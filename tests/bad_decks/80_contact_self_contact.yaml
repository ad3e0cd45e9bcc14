# expect: 14:28 self contact (master = slave) is not available yet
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
  - {slave: plate, master: plate}
control: {end_time: 10}
