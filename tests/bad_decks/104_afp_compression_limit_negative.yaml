# expect: 10:56 compression_limit must be > 0, found -8e-06 GPa
afpform: 1
curves:
  transverse: {x: [0, 0.08, 0.3], y: [0, 3.8e-5, 2.5e-5]}
materials:
  ply:
    type: afp_ud
    density: 1.193e-6
    fibre: {E1: 20}
    transverse: {curve: transverse, compression_limit: "-8e-6 GPa"}
    shear:
      reference_table: {cos_phi: [0, 0.1, 0.5], G_cos_phi: [0, 1.5e-5, 1.0e-9]}
    bending: {E1: 1.727, E2: 7.19e-4}
parts:
  plate:
    mesh: {plate: {size: [100, 10], elements: [20, 2]}}
    section: {material: ply, thickness: 0.23}
control: {end_time: 10}
