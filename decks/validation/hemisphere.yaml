# Hemisphere stamping of a flat 4-ply AFP laminate (brief, "Forming validation geometries").
# Punch R 63.5 mm pushed 65.2 mm to full depth into a die cavity R 67.5 mm (entry radius
# 10 mm); a 5 kg blankholder ring free in z. Laminate 300 x 300 mm, 4 plies 0/0/0/0 of
# 0.23 mm, 2 mm shells (150/149/151/150 a side: adjacent plies share no node positions),
# mid-surfaces 0.5 mm apart. Friction 0.22 to the tools, 1.37 / 1.14 ply on ply, tack
# 1.0e-2 MPa, gravity. Stroke 120 ms, fibre modulus 2.5 GPa, no mass scaling; in-plane
# compression moduli 0.25 / 0.1 GPa; the rotations damped (q = 0.5 /ms).
# Compared with: the trials' fibre-angle means (hemisphere_areas.csv) and the taut-path
# draw-in (30.48 mm along the fibres).
#   afpform run decks/validation/hemisphere.yaml --out results/hemisphere --threads 2
#   afpform compare results/hemisphere --measured decks/validation/hemisphere_areas.csv --weight overlap
# Results and limits: docs/validation.md, "Hemisphere"; why these choices: "Choices where the
# brief is silent". Short variant in make test, this deck in make regress; the quarter:
# hemisphere_quarter.yaml.
afpform: 1
title: Hemisphere stamping, 4 plies 0/0/0/0 (brief validation)
include: [../materials/t800-3900-2.yaml]
materials:
  t800_3900_2:
    fibre: {E1: "2.5 GPa", compression_modulus: "0.25 GPa"}  # see the header of
    transverse: {compression_modulus: "0.1 GPa"}                # hemisphere.yaml
curves:
  # punch stroke as a fraction of the travel (the scale on uz) over the forming time T
  # (x_scale = T = control.end_time): the speed rises as (1 - cos) over the first T/8, stays
  # at 8/7 travel/T, and falls the same way over the last T/8 (the punch ends at rest).
  # Halve the speed with --set curves.stroke.x_scale=240 --set control.end_time=240.
  # Generator: s(u) = (u - r/pi sin(pi u/r))/2 for u < r = 1/8, r/2 + (u - r) between,
  # mirrored at the end, divided by s(1) = 1 - r.
  stroke:
    x: [0, 0.015625, 0.03125, 0.046875, 0.0625, 0.078125, 0.09375, 0.109375, 0.125, 0.2, 0.3,
        0.4, 0.5, 0.6, 0.7, 0.8, 0.875, 0.890625, 0.90625, 0.921875, 0.9375, 0.953125,
        0.96875, 0.984375, 1]
    y: [0, 0.00022772, 0.00178007, 0.00578, 0.0129779, 0.0236371, 0.0374944, 0.0537991,
        0.0714286, 0.157143, 0.271429, 0.385714, 0.5, 0.614286, 0.728571, 0.842857, 0.928571,
        0.946201, 0.962506, 0.976363, 0.987022, 0.99422, 0.99822, 0.999772, 1]
    x_scale: 120
parts:
  ply1:
    mesh: {plate: {size: [300, 300], elements: [150, 150], origin: [-150, -150, 0.125]}}
    section: {material: t800_3900_2, thickness: 0.23, fibre_angle: 0}
  ply2:
    mesh: {plate: {size: [300, 300], elements: [149, 149], origin: [-150, -150, 0.625]}}
    section: {material: t800_3900_2, thickness: 0.23, fibre_angle: 0}
  ply3:
    mesh: {plate: {size: [300, 300], elements: [151, 151], origin: [-150, -150, 1.125]}}
    section: {material: t800_3900_2, thickness: 0.23, fibre_angle: 0}
  ply4:
    mesh: {plate: {size: [300, 300], elements: [150, 150], origin: [-150, -150, 1.625]}}
    section: {material: t800_3900_2, thickness: 0.23, fibre_angle: 0}
  punch:
    rigid:
      surface: {hemisphere_punch: {radius: 63.5, h: 3, origin: [0, 0, 1.85], skirt: 10,
                                   direction: down}}
      motion: {uz: {curve: stroke, scale: -65.2}}
  die:
    rigid:
      surface: {die: {cavity_radius: 67.5, die_radius: 10, outer_size: 320, h: 4, depth: 70}}
  blankholder:
    rigid:
      surface: {annular_blankholder: {inner_radius: 77.5, outer_size: 320, h: 5,
                                      origin: [0, 0, 1.745]}}
      free: [uz]
      mass: 5 kg
sets:
  # 11 mm at the edge midpoints of the top ply (draw-in histories)
  top_xmin: {part: ply4, select: {box: {min: [-150.5, -5.5, -100], max: [-149.5, 5.5, 100]}}}
  top_xmax: {part: ply4, select: {box: {min: [149.5, -5.5, -100], max: [150.5, 5.5, 100]}}}
  top_ymin: {part: ply4, select: {box: {min: [-5.5, -150.5, -100], max: [5.5, -149.5, 100]}}}
  top_ymax: {part: ply4, select: {box: {min: [-5.5, 149.5, -100], max: [5.5, 150.5, 100]}}}
loads:
  gravity: {acceleration: [0, 0, -9.81e-3]}
  # damping of the shells' rotations only (their nodal inertia m (A/8 + t^2/12) is a numerical
  # one): undamped, 96 % of the kinetic energy at the end of the stroke was the ringing of the
  # rotations (docs/notebook/2026-12-21-step-rotations-mesh-half-speed.md); no drag on the laminate
  damping: [{q: 0.5, dofs: rotations}]
contacts:
  - {slave: ply4, master: punch, friction: 0.22}
  - {slave: ply4, master: blankholder, friction: 0.22}
  - {slave: ply1, master: die, friction: 0.22}
  # one-way ply pairs (the upper ply's nodes on the lower ply's shells): half the cost of
  # two-way pairs. Exact enough on 2 mm shells: a lower ply's facet sags h^2 / 8R = 0.008 mm
  # between its nodes over the punch, against the 0.27 mm between the plies (on 15 mm
  # shells it is 0.44 mm, so the short variant in make test uses two-way pairs)
  - {slave: ply2, master: ply1, friction: {along: 1.37, across: 1.14}, tack: "1.0e-2 MPa",
     two_way: false}
  - {slave: ply3, master: ply2, friction: {along: 1.37, across: 1.14}, tack: "1.0e-2 MPa",
     two_way: false}
  - {slave: ply4, master: ply3, friction: {along: 1.37, across: 1.14}, tack: "1.0e-2 MPa",
     two_way: false}
control:
  end_time: 120
output:
  frames: {every: 12, wrinkle_length: 30}
  histories:
    every: 1
    nodes:
      - {set: top_xmin, fields: [displacement, draw_in]}
      - {set: top_xmax, fields: [displacement, draw_in]}
      - {set: top_ymin, fields: [displacement, draw_in]}
      - {set: top_ymax, fields: [displacement, draw_in]}
