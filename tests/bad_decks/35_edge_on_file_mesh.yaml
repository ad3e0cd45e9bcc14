# expect: 10:32 the 'edge' selector needs a part with a generated plate mesh
afpform: 1
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
  sheet:
    mesh: {file: {path: ../deck_fixtures/square.vtk}}
    section: {material: steel, thickness: 1.0}
sets:
  left: {part: sheet, select: {edge: xmin}}
control: {end_time: 10}
