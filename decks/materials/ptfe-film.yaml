# PTFE release film, the foil the trials' plies were wrapped in (material elastic).
#
# Source: none measured for the trials (the brief names the foil, not its grade). Handbook
# values for unfilled PTFE film: E about 0.4 GPa (0.3-0.6 from 23 to 65 degC), nu 0.46,
# 2.2 g/cm^3; 0.05 mm is a common release-film thickness. Linear elastic: PTFE yields near
# 8-12 MPa, which the film in the hemisphere deck reaches only in its most stressed tenth.
# Friction of the film on aluminium: the brief's aluminium / release ply value, 0.22; on the
# prepreg: not measured, 0.22 taken too. The hemisphere's 45° areas depend on the film's
# stiffness (docs/validation.md, "Hemisphere"): replace these values by the film's data.
#
# Use it from a deck with
#   include: [../materials/ptfe-film.yaml]
#   parts:
#     foil: {section: {material: ptfe_film, thickness: 0.05}}

materials:
  ptfe_film: {type: elastic, density: "2.2e-6 kg/mm^3", E: "0.4 GPa", nu: 0.46}
