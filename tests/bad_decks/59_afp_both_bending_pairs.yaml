# expect: 16:7 give exactly one of the pairs (E1, E2) or (B1, B2) in bending, found both 'E1' and 'B1'
afpform: 1
curves:
  transverse: {x: [0, 0.08, 0.3], y: [0, 3.8e-5, 2.5e-5]}
materials:
  ply:
    type: afp_ud
    density: 1.193e-6
    fibre: {E1: 20}
    transverse: {curve: transverse}
    shear:
      reference_table: {cos_phi: [0, 0.1, 0.5], G_cos_phi: [0, 1.5e-5, 1.0e-9]}
    bending:
      E1: 1.727
      E2: 7.19e-4
      B1: "1.742 N*mm^2/mm"
      B2: "7.8e-4 N*mm^2/mm"
parts:
  plate:
    mesh: {plate: {size: [100, 10], elements: [20, 2]}}
    section: {material: ply, thickness: 0.23}
control: {end_time: 10}
