# A part meshed from the file sheet.vtu next to this deck. The tests copy this deck into a
# temporary folder and write sheet.vtu there (good, or broken in various ways) with meshio.
# Errors in the file are reported at the part's mesh key: line 10, column 5.
afpform: 1
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
  sheet:
    section: {material: steel, thickness: 1.0}
    mesh: {file: {path: sheet.vtu}}
control: {end_time: 1}
