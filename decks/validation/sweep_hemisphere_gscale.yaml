# afpform sweep decks/validation/sweep_hemisphere_gscale.yaml
# The hemisphere over the shear-modulus scale G x 1, 2, 3, 5 (the brief: forming looked most
# realistic at 2), one summary row per scale: the largest wrinkle indicator and transverse
# strain, the top ply's wrinkles (how many, their area), the largest shear angle and the
# draw-in at the four edge midpoints of the top ply.
# This file runs the deck on 5 mm shells (60, 59, 61, 60 a side; about 3 min a run here);
# delete the four mesh lines under 'set' for the deck's 2 mm shells (about 70 min a run).
deck: hemisphere.yaml
out: ../../results/sweep_hemisphere_gscale
grid:
  materials.t800_3900_2.shear.scale: [1, 2, 3, 5]
set:
  parts.ply1.mesh.plate.elements: [60, 60]
  parts.ply2.mesh.plate.elements: [59, 59]
  parts.ply3.mesh.plate.elements: [61, 61]
  parts.ply4.mesh.plate.elements: [60, 60]
workers: 2
threads: 1
summary:
  wrinkle_max: {frame_field: wrinkle, reduce: max}
  # the top ply's wrinkles: regions of 3 or more cells with an indicator above 10 deg,
  # and their area [mm^2] (docs/sweep.md)
  wrinkles_top: {frame_field: wrinkle, reduce: regions_above, threshold: 10, part: ply4,
                 min_cells: 3}
  wrinkled_area_top: {frame_field: wrinkle, reduce: area_above, threshold: 10, part: ply4}
  eps2_max: {frame_field: eps2, reduce: max}
  shear_max: {frame_field: shear_angle, reduce: absmax}
  draw_in_xmin: {series: nodes/top_xmin/draw_in, reduce: final, combine: mean}
  draw_in_xmax: {series: nodes/top_xmax/draw_in, reduce: final, combine: mean}
  draw_in_ymin: {series: nodes/top_ymin/draw_in, reduce: final, combine: mean}
  draw_in_ymax: {series: nodes/top_ymax/draw_in, reduce: final, combine: mean}
  kinetic_max: {series: energy/kinetic, reduce: max}
  internal_final: {series: energy/internal, reduce: final}
