# expect: 14:17 a carrier moves a free axis, and uy is not free (add it to 'free')
afpform: 1
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
  plate:
    mesh: {plate: {size: [100, 100], elements: [10, 10]}}
    section: {material: steel, thickness: 1.0}
  holder:
    rigid:
      surface: {rectangle: {size: 200, h: 5}}
      free: [uz]
      mass: "0.1 kg"
      carrier: {uy: {curve: down}}
curves:
  down: {x: [0, 10], y: [0, -1]}
contacts:
  - {slave: plate, master: holder}
control: {end_time: 10}
