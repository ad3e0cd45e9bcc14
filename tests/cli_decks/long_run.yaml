# The shipped cantilever, run for a very long time (minutes) with frequent frames: the
# Ctrl-C test interrupts it after a few seconds. Exercises include + merge as well.
afpform: 1
include: [../../decks/examples/cantilever_plate.yaml]
title: Cantilever plate, long run (Ctrl-C test)
control: {end_time: 5000}
output:
  frames: {every: 1.0}
  histories: {every: 0.5}
