# expect: 13:22 or one of all, translations, rotations, xsymm, ysymm, zsymm, found string 'everything'
afpform: 1
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
  plate:
    mesh: {plate: {size: [100, 10], elements: [20, 2]}}
    section: {material: steel, thickness: 1.0}
control: {end_time: 10}
sets:
  root: {part: plate, select: {edge: xmin}}
boundary:
  - {set: root, fix: everything}
