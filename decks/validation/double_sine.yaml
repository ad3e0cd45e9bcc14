# Double Sine stamping of a flat 4-ply AFP laminate (brief, "Forming validation geometries"):
# z = A (cos kx + cos ky), wavelength 159.59 mm, A = 12.7 mm, a crest at the centre. The die
# is the surface; the punch (r < 112 mm) and the blankholder (the rest) are the surface offset
# by the stack (1.75 mm). The blankholder rides on the punch's curve (rigid.carrier) and
# presses with 49.05 N (the hemisphere's 5 kg). Laminate, contacts and material as in
# hemisphere.yaml; ply pairs with `normal: smooth_max`. Process: 0-100 ms settling under
# gravity with damping q = 0.02 /ms, then the 120 ms stroke.
# Compared with: an inextensible fibre on the die's centre section (the top ply's centre
# fibre within 0.6 mm) and the draping estimate in double_sine_areas.csv (no measured angles).
#   afpform run decks/validation/double_sine.yaml --out results/double_sine --threads 2
#   afpform compare results/double_sine --measured decks/validation/double_sine_areas.csv
# Results and limits: docs/validation.md, "Double Sine". Short variant in make test, this
# deck in make regress; the quarter: double_sine_quarter.yaml.
afpform: 1
title: Double Sine stamping, 4 plies 0/0/0/0 (brief validation)
include: [../materials/t800-3900-2.yaml]
materials:
  t800_3900_2:
    fibre: {E1: "2.5 GPa", compression_modulus: "0.25 GPa"}  # see the header of
    transverse: {compression_modulus: "0.1 GPa"}                # hemisphere.yaml
curves:
  # punch stroke as a fraction of the travel (the scale on uz) over the forming time T
  # (x_scale = T = control.end_time - x_shift): the speed rises as (1 - cos) over the first T/8, stays
  # at 8/7 travel/T, and falls the same way over the last T/8 (the punch ends at rest).
  # Halve the speed with --set curves.stroke.x_scale=240 --set control.end_time=340.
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
    x_shift: 100                   # after the settling stage
  settle: {x: [0, 90, 100], y: [1, 1, 0]}   # the laminate's damping during the settling stage
parts:
  ply1:
    mesh: {plate: {size: [300, 300], elements: [150, 150], origin: [-150, -150, 25.525]}}
    section: {material: t800_3900_2, thickness: 0.23, fibre_angle: 0}
  ply2:
    mesh: {plate: {size: [300, 300], elements: [149, 149], origin: [-150, -150, 26.025]}}
    section: {material: t800_3900_2, thickness: 0.23, fibre_angle: 0}
  ply3:
    mesh: {plate: {size: [300, 300], elements: [151, 151], origin: [-150, -150, 26.525]}}
    section: {material: t800_3900_2, thickness: 0.23, fibre_angle: 0}
  ply4:
    mesh: {plate: {size: [300, 300], elements: [150, 150], origin: [-150, -150, 27.025]}}
    section: {material: t800_3900_2, thickness: 0.23, fibre_angle: 0}
  punch:
    rigid:
      surface: {double_sine: {wavelength: 159.59, amplitude: 12.7, size: 320, h: 3,
                              origin: [0, 0, 50.85], normal: down, peak_at_origin: true,
                              clearance: 1.75, radius: 112}}
      motion: {uz: {curve: stroke, scale: -50.85}}
  die:
    rigid:
      surface: {double_sine: {wavelength: 159.59, amplitude: 12.7, size: 320, h: 3,
                              peak_at_origin: true}}
  blankholder:
    rigid:
      surface: {double_sine_blankholder: {wavelength: 159.59, amplitude: 12.7, size: 320, h: 4,
                                          origin: [0, 0, 50.88], peak_at_origin: true,
                                          inner_radius: 112, clearance: 1.75}}
      free: [uz]                                       # pressed with 5 kg's weight, lowered
      mass: 0.01 kg                                    # with the punch (see the header)
      force: [0, 0, -49.05 N]
      carrier: {uz: {curve: stroke, scale: -50.85}}
sets:
  top_xmin: {part: ply4, select: {box: {min: [-150.5, -5.5, -100], max: [-149.5, 5.5, 100]}}}
  top_xmax: {part: ply4, select: {box: {min: [149.5, -5.5, -100], max: [150.5, 5.5, 100]}}}
  top_ymin: {part: ply4, select: {box: {min: [-5.5, -150.5, -100], max: [5.5, -149.5, 100]}}}
  top_ymax: {part: ply4, select: {box: {min: [-5.5, 149.5, -100], max: [5.5, 150.5, 100]}}}
loads:
  gravity: {acceleration: [0, 0, -9.81e-3]}
  damping:
    - {q: 0.02, curve: settle}                       # the settling stage
    # the shells' rotations (their inertia is numerical), as in hemisphere.yaml: on the 5 mm
    # quarter the kinetic energy at the end 1.0e-4 J against 2.1e-3 undamped; fibre angles on
    # the top ply within a median 0.29 deg (docs/notebook/2026-12-21-step-rotations-mesh-half-speed.md)
    - {q: 0.5, dofs: rotations}
contacts:
  - {slave: ply4, master: punch, friction: 0.22}
  - {slave: ply4, master: blankholder, friction: 0.22}
  - {slave: ply1, master: die, friction: 0.22}
  # one-way ply pairs as in hemisphere.yaml (a 2 mm facet sags 0.01 mm over the crests,
  # radius 51 mm; the short variant in make test uses two-way pairs)
  # normal: smooth_max (docs/model.md "Several facets"): in the closing pockets of 207-220 ms
  # the closest facet and the pocket walls pumped (the tools supplied 0.136 J from 193 to
  # 220 ms, the contacts dissipated 0.336 J); with the smooth maximum the 2 mm quarter from
  # 0 ms keeps the law to the end (used - supplied <= 0; -0.014 J at 215 ms, the penalty
  # energy of the squeezed stack), its punch force peaks at 127 N (268 N before)
  - {slave: ply2, master: ply1, friction: {along: 1.37, across: 1.14}, tack: "1.0e-2 MPa",
     two_way: false, normal: smooth_max}
  - {slave: ply3, master: ply2, friction: {along: 1.37, across: 1.14}, tack: "1.0e-2 MPa",
     two_way: false, normal: smooth_max}
  - {slave: ply4, master: ply3, friction: {along: 1.37, across: 1.14}, tack: "1.0e-2 MPa",
     two_way: false, normal: smooth_max}
control:
  end_time: 220                                    # 100 ms settling + 120 ms stroke
output:
  frames: {every: 12, wrinkle_length: 30}
  histories:
    every: 1
    nodes:
      - {set: top_xmin, fields: [displacement, draw_in]}
      - {set: top_xmax, fields: [displacement, draw_in]}
      - {set: top_ymin, fields: [displacement, draw_in]}
      - {set: top_ymax, fields: [displacement, draw_in]}
