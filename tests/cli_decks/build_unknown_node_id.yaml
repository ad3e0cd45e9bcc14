# expect: 12:5 ids: 1 unknown node number(s): 999; the mesh numbers its 33 nodes from 1 to 33
# Node 999 does not exist in a 10 x 2 plate (33 nodes).
afpform: 1
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
  plate:
    mesh: {plate: {size: [100, 10], elements: [10, 2]}}
    section: {material: steel, thickness: 1.0}
sets:
  pins:
    select: {ids: [1, 2, 999]}
    part: plate
boundary:
  - {set: pins, fix: translations}
control: {end_time: 1}
