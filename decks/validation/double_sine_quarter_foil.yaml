# The quarter Double Sine (double_sine_quarter.yaml, included) with the trials' foil wrap, as
# hemisphere_quarter_foil.yaml: two PTFE films (decks/materials/ptfe-film.yaml, 0.05 mm, 73
# elements a side), one between the punch and blankholder and ply 4, one between ply 1 and
# the die; friction 0.22 at every film contact. Plies and tools move up by the same offsets
# as the hemisphere's foil deck: films 0.03 and 1.83 above the die's crest, plies
# 0.185-1.685, blankholder 1.86, punch 1.91 (its clearance).
# Compared with: the centre fibre on the die's centre section and the draping estimate
# (double_sine_areas.csv), as the plain quarter.
#   afpform run decks/validation/double_sine_quarter_foil.yaml --out results/ds_foil --threads 2
#   afpform compare results/ds_foil --measured decks/validation/double_sine_areas.csv
# Results: docs/validation.md, "Double Sine".
afpform: 1
title: Double Sine stamping, quarter model, 4 plies 0/0/0/0 wrapped in PTFE film
include: [double_sine_quarter.yaml, ../materials/ptfe-film.yaml]
parts:
  ply1: {mesh: {plate: {origin: [0, 0, 25.585]}}}
  ply2: {mesh: {plate: {origin: [0, 0, 26.085]}}}
  ply3: {mesh: {plate: {origin: [0, 0, 26.585]}}}
  ply4: {mesh: {plate: {origin: [0, 0, 27.085]}}}
  foil_bot:
    mesh: {plate: {size: [150, 150], elements: [73, 73], origin: [0, 0, 25.43]}}
    section: {material: ptfe_film, thickness: 0.05}
  foil_top:
    mesh: {plate: {size: [150, 150], elements: [73, 73], origin: [0, 0, 27.23]}}
    section: {material: ptfe_film, thickness: 0.05}
  punch:
    rigid:
      surface: {double_sine: {clearance: 1.91}}
  blankholder:
    rigid:
      surface: {double_sine_blankholder: {clearance: 1.83}}
contacts:
  - {slave: foil_top, master: punch, friction: 0.22}
  - {slave: foil_top, master: blankholder, friction: 0.22}
  - {slave: foil_bot, master: die, friction: 0.22}
  - {slave: foil_top, master: ply4, friction: 0.22, two_way: false}
  - {slave: ply1, master: foil_bot, friction: 0.22, two_way: false}
  - {slave: ply2, master: ply1, friction: {along: 1.37, across: 1.14}, tack: "1.0e-2 MPa",
     two_way: false, normal: smooth_max}
  - {slave: ply3, master: ply2, friction: {along: 1.37, across: 1.14}, tack: "1.0e-2 MPa",
     two_way: false, normal: smooth_max}
  - {slave: ply4, master: ply3, friction: {along: 1.37, across: 1.14}, tack: "1.0e-2 MPa",
     two_way: false, normal: smooth_max}
