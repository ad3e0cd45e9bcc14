# expect: 14:15 set 'skin' is a node set, but a fluid cell boundary needs an element set
afpform: 1
materials:
  film: {type: neo_hookean, density: 1.0e-6, mu: 1.0e-3}
parts:
  bag:
    mesh: {sphere: {radius: 50, divisions: 4}}
    section: {material: film, thickness: 0.5}
sets:
  skin: {part: bag, select: {all: true}}
fluid_cells:
  gas:
    boundary:
      - {set: skin}
    pressure: {value: "1 kPa"}
control: {end_time: 10}
