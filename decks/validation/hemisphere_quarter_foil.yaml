# The quarter hemisphere (hemisphere_quarter.yaml, included) with the trials' foil wrap: two
# PTFE films (decks/materials/ptfe-film.yaml, 0.05 mm, 73 elements a side), one between the
# punch and ply 4, one between ply 1 and the die; friction 0.22 at every film contact. The
# plies and tools move up to make room: films at z = 0.03 and 1.83, plies at 0.185-1.685,
# blankholder 1.86, punch 1.91. Why: the films' tension presses the stack onto the punch and
# holds its fibres against the sideways slide that puts area 10 on the geodesic.
# Compared with: the trials' fibre-angle means (hemisphere_areas.csv).
#   afpform run decks/validation/hemisphere_quarter_foil.yaml --out results/hemi_foil --threads 2
#   afpform compare results/hemi_foil --measured decks/validation/hemisphere_areas.csv --weight overlap
# Results: docs/validation.md, "Hemisphere"; docs/notebook/2026-12-25-hemisphere-drift-and-foil.md.
afpform: 1
title: Hemisphere stamping, quarter model, 4 plies 0/0/0/0 wrapped in PTFE film
include: [hemisphere_quarter.yaml, ../materials/ptfe-film.yaml]
parts:
  ply1: {mesh: {plate: {origin: [0, 0, 0.185]}}}
  ply2: {mesh: {plate: {origin: [0, 0, 0.685]}}}
  ply3: {mesh: {plate: {origin: [0, 0, 1.185]}}}
  ply4: {mesh: {plate: {origin: [0, 0, 1.685]}}}
  foil_bot:
    mesh: {plate: {size: [150, 150], elements: [73, 73], origin: [0, 0, 0.03]}}
    section: {material: ptfe_film, thickness: 0.05}
  foil_top:
    mesh: {plate: {size: [150, 150], elements: [73, 73], origin: [0, 0, 1.83]}}
    section: {material: ptfe_film, thickness: 0.05}
  punch:
    rigid:
      surface: {hemisphere_punch: {origin: [0, 0, 1.91]}}
  blankholder:
    rigid:
      surface: {annular_blankholder: {origin: [0, 0, 1.86]}}
contacts:
  - {slave: foil_top, master: punch, friction: 0.22}
  - {slave: foil_top, master: blankholder, friction: 0.22}
  - {slave: foil_bot, master: die, friction: 0.22}
  - {slave: foil_top, master: ply4, friction: 0.22, two_way: false}
  - {slave: ply1, master: foil_bot, friction: 0.22, two_way: false}
  - {slave: ply2, master: ply1, friction: {along: 1.37, across: 1.14}, tack: "1.0e-2 MPa",
     two_way: false}
  - {slave: ply3, master: ply2, friction: {along: 1.37, across: 1.14}, tack: "1.0e-2 MPa",
     two_way: false}
  - {slave: ply4, master: ply3, friction: {along: 1.37, across: 1.14}, tack: "1.0e-2 MPa",
     two_way: false}
