# expect: 14:15 a force acts on free axes, and ux is not free (add it to 'free' or give 0)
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
      force: ["1 N", 0, "-10 N"]
contacts:
  - {slave: plate, master: holder}
control: {end_time: 10}
