# A neo-Hookean balloon (R = 50 mm, t = 0.5 mm, mu = 1 MPa) inflated by air mass inflow
# through its pressure maximum. The fluid cell computes the enclosed volume every step and
# the isothermal gas law gives the pressure: p V = m R T. Expected (docs/model.md): the
# gauge pressure follows p = 2 mu t0 A0 / (3 V0) (1/lambda - 1/lambda^7), lambda =
# (V/V0)^(1/3), peaking at 12.4 kPa at lambda = 1.383, within 0.3 %; a prescribed pressure
# ramp would snap through at the peak instead (try: replace gas by pressure: {value: ...}).
afpform: 1
title: Balloon inflated by gas mass inflow (fluid cell)
curves:
  fill: {x: [0, 10, 1000], y: [0, 1, 1]}
materials:
  film: {type: neo_hookean, density: 1.0e-6, mu: "1 MPa", bending_factor: 0.01}
parts:
  balloon:
    mesh: {sphere: {radius: 50, divisions: 12}}
    section: {material: film, thickness: 0.5}
fluid_cells:
  air:
    boundary: [{part: balloon}]
    gas:
      law: isothermal            # or adiabatic (gamma 1.4)
      temperature: 20 degC
      inflow: {rate: "12 g/s", curve: fill}
loads:
  damping: [{q: 0.5}]            # quasi-static inflation
control: {end_time: 150}
output:
  histories: {every: 1}
  frames: {every: 10}
