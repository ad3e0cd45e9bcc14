# expect: inc/bad_materials.yaml:7:9 expected a plain number (no units), found '0.3 mm' which is a length
afpform: 1
include: [inc/bad_materials.yaml]
parts:
  plate:
    mesh: {plate: {size: [100, 10], elements: [20, 2]}}
    section: {material: steel, thickness: 1.0}
control: {end_time: 10}
