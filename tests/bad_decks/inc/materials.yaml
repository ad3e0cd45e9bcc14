# materials shared by some bad decks
materials:
  alu: {type: elastic, density: 2.7e-6, E: "70 GPa", nu: 0.33}
