# The picture frame test (picture_frame.yaml) with the shear response calibrated on it
# (../materials/t800-3900-2-pft-shear.yaml, from calibrate_picture_frame.yaml): the machine
# force follows the brief's F_m(d) within 5 % from 5 to 70 mm.
#   afpform run decks/characterization/picture_frame_calibrated.yaml && afpform post results/picture_frame_calibrated
include: [picture_frame.yaml, ../materials/t800-3900-2-pft-shear.yaml]
title: Picture frame test (brief test 4), calibrated shear
