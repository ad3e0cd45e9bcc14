# expect: 8:37 control.max_memory is 10 MiB
# 100 x 100 shells fit any machine, but not the 10 MiB the deck allows.
afpform: 1
materials:
  steel: {type: elastic, density: 7.85e-6, E: 210, nu: 0.3}
parts:
  plate:
    mesh: {plate: {size: [100, 10], elements: [100, 100]}}
    section: {material: steel, thickness: 1.0}
control: {end_time: 1, max_memory: "10 MiB"}
