# A shared library included by tests/cli/test_deck.py decks.
include: [sub/more.yaml]
materials:
  steel: {type: elastic, density: 7.85e-6, E: "200 GPa", nu: 0.3}
  alu:
    type: elastic
    density: "2.7 g/cm^3"
    E: "70 GPa"
    nu: 0.33
control: {end_time: 5, dt_scale: 0.5}
boundary:
  - {set: a, fix: all}
  - {set: b, fix: all}
