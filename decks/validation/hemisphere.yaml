# Hemisphere stamping of a flat 4-ply AFP laminate (brief, "Forming validation geometries").
#
# Tools (z up; the die's top face is z = 0):
# - punch: hemisphere R 63.5 mm (the brief) above the laminate, pole down, with a 10 mm shank;
#   pushed down by the stroke curve to full depth: the pole travels 65.2 mm, the radius plus
#   the stack (pole from z = 1.85 to -63.35, 0.15 mm above the 4th ply's offset in the die).
# - die: flat top face with a round cavity of radius 67.5 mm (clearance 4 mm, about twice the
#   1.73 mm stack as modelled: 3 x 0.5 mm offsets + 0.23 mm), entry radius 10 mm, 70 mm deep.
#   The brief gives neither; these are common values for this punch size.
# - blankholder: a flat ring over the flange (hole 77.5 mm = cavity + entry radius, so it
#   never presses in the fillet), 5 kg resting on the laminate under gravity (free in z):
#   49 N on 7.1e4 mm^2, 6.9e-4 MPa, close to the 7.8e-4 MPa of the friction tests.
# Laminate: 300 x 300 mm, 4 plies 0/0/0/0 of 0.23 mm, 2 mm shells along the fibres (x), one
# shell layer per ply, mid-surfaces 0.5 mm apart (z = 0.125, 0.625, 1.125, 1.625: the first
# 0.01 mm above the die). The nodes of adjacent plies must not lie on top of each other (the
# brief): instead of shifting the plies in plane (which moves every ply off the punch axis:
# a 0.5 mm shift per ply let the blank slide 20 mm along the fibres over the punch on a
# coarse mesh, one flange drawing in 51 mm and the other 12 mm), the plies have 150, 149,
# 151 and 150 elements a side (2.0, 2.013, 1.987, 2.0 mm): every ply is mirror symmetric
# about the punch axis and adjacent plies share no node positions off the centre lines.
# Contacts: ply-tool friction 0.22 (aluminium / release ply: the PTFE foil), ply-ply friction
# 1.37 along / 1.14 across the fibres (ply 0 / ply 0 and ply 90 / ply 90 sled tests) with tack
# 1.0e-2 MPa. Gravity 9.81 m/s^2.
#
# Speed, time step and inertia. The brief's trials formed at 200 mm/min (3.3e-3 mm/ms): 2e7
# steps at the natural step, weeks on this machine; the deck forms in 120 ms instead. The
# kinetic energy of the laminate is mostly the part carried by the punch, KE ~ m v^2, and
# must stay small against the little energy this soft laminate stores (0.3 J at full depth);
# mass scaling gives no way out (KE/IE ~ (v dt)^2 at a fixed number of steps T/dt). Chosen:
# - fibre modulus E1 = 2.5 GPa instead of the card's 20 GPa (itself a numerical choice):
#   fibre strains stay below 0.6 % (5 mm run: eps1 in the frames), and the
#   natural step of a 2 mm shell grows to 1.09e-3 ms without added mass;
# - a smooth stroke (curve 'stroke') over T = 120 ms, 0.62 mm/ms at the peak;
# - no mass scaling (the run log reports the added mass: none). The step falls late in the
#   stroke (4.45e-4 ms at the end on the 2 mm quarter deck: flange elements sheared past
#   70 deg, where the tows slide along each other). Mass scaling during the run
#   (control.mass_scaling: {dt_min: 1.0e-3, dynamic: true}) would cap that, but on the 2 mm
#   quarter it inverted an element of ply3 at 66.3 ms (docs/validation.md, "Quarter model");
#   selective mass scaling (control.selective_mass_scaling: {beta: 3}), which keeps the
#   carried mass, doubles the step but its solve costs as much: no faster on 2 mm shells;
#   beta 8 was 1.5-1.7x faster, moved the energies by 15 % and blew up at the pole at
#   115 ms (docs/validation.md, "Selective mass scaling");
# - in-plane compression moduli: fibre 0.25 GPa (0.1 E1; the card's default is 0.01 E1) and
#   transverse 0.1 GPa (the card: the transverse curve's initial slope, 1 MPa). With the
#   card's values the flange, compressed around the hoop under the light blankholder, is
#   crushed in plane instead of wrinkling: on 5 mm shells an element near the die entry
#   reached eps1 = -3.8, a shear angle of 88 deg and 223 mm "thickness" at 76 % of the stroke
#   and the step collapsed. A compacted laminate cannot shorten in plane; it wrinkles.
#   (A fibre compression modulus equal to E1 went unstable at 14 ms on 10 mm shells: without
#   the bimodular law's 1.3 step factor the nominal step is too long; left for later.)
# - the rotations damped (loads.damping, dofs: rotations, q = 0.5 /ms: a decay time of 2 ms
#   against the 120 ms stroke). The shells' rotational inertia is numerical, and their rotations
#   rang: on the 5 mm quarter the rotational kinetic energy rose to 2.2e-3 J, 96 % of all the
#   kinetic energy with the punch at rest. Damped, KE/IE from half the stroke on is at most
#   0.076 (undamped 0.104), at the end 0.003 (0.042); the damping takes 0.011 J of the 0.070 J
#   external work.
# The acceptance (kinetic below 5 % of internal energy through the forming, fibre angles
# within 1 deg at half the speed) is measured in docs/validation.md: on the 2 mm quarter
# (6b1c2b0) half the speed moves the area means by at most 0.77 deg (element centres) and
# brings KE/IE under 5 % from a third of the stroke on (0.124 at this speed), in 42.5 min.
#
# Short variant (make test): 10 mm shells, 2 plies (tests/test_validation.py); the full deck
# runs in make regress.
# Quarter model: hemisphere_quarter.yaml is this deck on the quarter x, y >= 0 with mirror
# conditions (a quarter of the cost; docs/validation.md, "Quarter model").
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
  # rotations (docs/validation.md, "Where the kinetic energy is"); no drag on the laminate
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
