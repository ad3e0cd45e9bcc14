# part of the include cycle of 28_include_cycle.yaml
include:
  - ../28_include_cycle.yaml
title: cycle
