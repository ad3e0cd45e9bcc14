# expect: 12:57 gamma_lock must be < 90, found 114.592 deg ('2 rad')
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
      bilinear: {G: 1.5e-5, G_lock: 1.5e-4, gamma_lock: "2 rad"}
    bending: {E1: 1.727, E2: 7.19e-4}
parts:
  plate:
    mesh: {plate: {size: [100, 10], elements: [20, 2]}}
    section: {material: ply, thickness: 0.23}
control: {end_time: 10}
