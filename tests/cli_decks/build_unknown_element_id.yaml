# expect: 13:5 ids: 1 unknown element number(s): 31; the mesh numbers its 20 elements from 1 to 20
# Element 31 does not exist in a 10 x 2 plate (20 elements).
afpform: 1
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
  plate:
    mesh: {plate: {size: [100, 10], elements: [10, 2]}}
    section: {material: steel, thickness: 1.0}
sets:
  patch:
    kind: elements
    select: {ids: [3, 31]}
    part: plate
loads:
  pressure: [{set: patch, value: 1.0e-6}]
control: {end_time: 1}
