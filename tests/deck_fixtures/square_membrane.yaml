afpform: 1
title: Clamped square membrane under a prescribed pressure (tests/verification/test_fluid_cell.py)
curves:
  ramp: {x: [0, 10, 40], y: [0, 1, 1]}
materials:
  film: {type: elastic, density: 1.4e-6, E: 3.0, nu: 0.3}
parts:
  film:
    mesh: {plate: {size: [200, 200], elements: [40, 40], origin: [-100, -100, 5]}}
    section: {material: film, thickness: 0.1}
  wall:     # closes the cell under the membrane: the volume is the bulge
    rigid: {surface: {rectangle: {size: 200, h: 50, origin: [0, 0, 5], normal: "-z"}}}
sets:
  left: {part: film, select: {edge: xmin}}
  right: {part: film, select: {edge: xmax}}
  bottom: {part: film, select: {box: {min: [-99, -101, 0], max: [99, -99, 10]}}}
  top: {part: film, select: {box: {min: [-99, 99, 0], max: [99, 101, 10]}}}
  centre: {part: film, select: {box: {min: [-0.1, -0.1, 0], max: [0.1, 0.1, 10]}}}
boundary:
  - {set: left, fix: translations}
  - {set: right, fix: translations}
  - {set: bottom, fix: translations}
  - {set: top, fix: translations}
fluid_cells:
  air:
    boundary: [{part: film}, {part: wall}]
    pressure: {value: "5.85 kPa", curve: ramp}
loads:
  damping: [{q: 1.0}]
control: {end_time: 40}
output:
  histories: {every: 1, nodes: [{set: centre, fields: [displacement]}]}
  frames: {every: 40}
  progress: false
