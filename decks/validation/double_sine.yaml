# Double Sine stamping of a flat 4-ply AFP laminate (brief, "Forming validation geometries"):
# two intersecting sinusoidal waves, wavelength 2 pi inch = 159.59 mm, amplitude 1/2 inch =
# 12.7 mm each (z = A (cos kx + cos ky), a 25.4 mm crest at the centre, valleys of -25.4 mm at
# (+-lambda/2, +-lambda/2); the 300 mm laminate spans almost one period each way). Same
# laminate and process as hemisphere.yaml (read its header): 4 plies 0/0/0/0 of 0.23 mm,
# 2 mm shells (150, 149, 151, 150 a side), mid-surfaces 0.5 mm apart, friction 0.22 to the
# tools (PTFE foil), 1.37 / 1.14 ply on ply with tack 1.0e-2 MPa, gravity, fibre modulus
# 2.5 GPa (the time step without mass scaling), a smooth stroke over 120 ms after a 100 ms
# settling stage (below).
#
# Tools (z up), 320 mm squares:
# - die: the double sine itself (normals up); the bottom ply's mid-surface starts 0.125 mm
#   above its crest (z = 25.525).
# - punch: the double sine over the inner disc of radius 112 mm (0.35 x 320), offset 1.75 mm
#   up along its exact normal (the modelled stack: 3 x 0.5 mm + 0.23 mm, so the gap to the
#   die is the same everywhere), normals down; pushed down by 50.85 mm, from its lowest point
#   0.1 mm above the top ply to the closed tool.
# - blankholder: the double sine outside that disc, offset 1.75 mm the same way, starting
#   with its lowest point 0.1 mm above the top ply. It presses the laminate with the weight
#   of the hemisphere's 5 kg ring (49.05 N, as a force on a light 0.01 kg ring) and hangs on
#   a carrier that moves with the punch (the stroke curve, rigid.carrier): it follows the
#   punch until the outer zone holds it up with that force, and then rests on it. Until
#   2026-12-23 it followed the punch by displacement down to the stack's clearance, and on
#   the 2 mm and 3 mm quarters a late event set in once the outer zone had wrinkled: at
#   188 ms (2 mm), 207 ms (3 mm): on the 3 mm quarter the clamp force rose to 26 N while the
#   external work rose at 0.0041 J/ms against 0.0012 before (0.0125 J/ms is 26 N at the
#   stroke's 0.48 mm/ms), and on 2 mm the kinetic energy rose 5x in 2 ms and the run stopped
#   at 200 ms (negative internal energy). From the same restart at 203 ms (3 mm) the pressed
#   ring keeps its force at 10-13 N, lifts up to 0.5 mm off its carrier, and the kinetic
#   energy falls instead (docs/validation.md, "The Double Sine's late event"; the event is
#   marginal: a 3 mm run of this deck to the end had none, its ring never lifting).
#   The 2 mm quarter of this deck still went violent at 196 ms, with the ring's force at
#   0.2-0.6 N. The cause there was the ply contact: nodes in the outer zone's sharp folds were
#   put on the wrong side of a facet and launched (docs/validation.md, "The 2 mm Double
#   Sine's late event is the ply contact's side"). With both side rules (2ae2140, d2c7686)
#   the 2 mm quarter runs to 220 ms with kinetic energy below 2.7e-3 J. Where the tools
#   close (207-220 ms), nodes pressed into several facets of a fold's pocket jittered until
#   every wall of a pocket pushed (874c6d9): the ply pairs' dissipation counter went from
#   2.4 J to 0.096 J (docs/validation.md, "The 2 mm Double Sine quarter runs to the end"),
#   and with smooth_max (below) to 0.023 J: the 2 mm quarter from 0 ms, 208 163 steps in
#   38.0 min on 2 threads, balance error 0.007 % (docs/validation.md, "The 2 mm Double Sine
#   quarter from 0 ms").
#
# Process: a settling stage, then the stroke (docs/validation.md, "The Double Sine: a
# settling stage, and a blankholder that follows the punch"):
# - 0-100 ms: the flat laminate lies on the die's crests over troughs 50 mm deep; gravity
#   drapes it onto the die under mass-proportional damping q = 0.02 /ms (terminal speed
#   g/q = 0.49 mm/ms; the curve 'settle' ramps it off from 90 to 100 ms). In the trials
#   (200 mm/min, 15 s a stroke) the laminate has sagged long before the punch arrives; in
#   the compressed 120 ms stroke without this stage it fell at g during the forming.
# - 100-220 ms: the punch stroke (curve 'stroke', x_shift 100), no damping.
# Why not a free blankholder under its weight (the brief's hemisphere process; this deck's
# until 2026-12-20): on the flat laminate a double-sine ring touches only over the troughs,
# so it fell freely with the laminate (-39.7 mm at 90 ms, no contact to 60 ms) and then
# slammed onto it (1 320 N at 105 ms, 10 mm shells); the 5 mm and 2 mm quarters blew up
# (76 ms; after 90 ms). Free after the settling stage on a 0.02 /ms dashpot it lagged the
# punch by 16.6 mm and never touched, and the flanges flapped (kinetic 0.03 J at 210 ms,
# 5 mm quarter); free during the settling stage it pre-formed the outer zone alone (internal
# energy 0.12 J, 10 mm) and sprang back 11 mm once the damping ended.
# Quarter model: double_sine_quarter.yaml is this deck on the quarter x, y >= 0 with mirror
# conditions (a quarter of the cost; docs/validation.md, "Quarter model").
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
    # the top ply within a median 0.29 deg (docs/validation.md, "Where the kinetic energy is")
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
