# expect: 11:10 no nodes within tol 0.0001 of the plane through [0, 0, 5] with normal [0, 0, 1]
# A plane set 5 mm above a flat plate (default tol 1e-6 x model size = 1e-4 mm).
afpform: 1
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
  plate:
    mesh: {plate: {size: [100, 10], elements: [10, 2]}}
    section: {material: steel, thickness: 1.0}
sets:
  high: {select: {plane: {point: [0, 0, 5], normal: [0, 0, 1]}}}
boundary:
  - {set: high, fix: all}
control: {end_time: 1}
