name: a-field-medium-6-r015
robot_radius: 0.15
robots:
- start:
  - 2.243
  - 3.756
  goal:
  - 0.364
  - -0.202
- start:
  - -0.137
  - 0.508
  goal:
  - 2.52
  - 4.606
- start:
  - -2.247
  - -2.809
  goal:
  - 3.147
  - -1.374
- start:
  - -3.509
  - 0.527
  goal:
  - 0.827
  - -4.919
- start:
  - -4.662
  - 0.638
  goal:
  - -1.261
  - 3.183
- start:
  - -3.239
  - -1.155
  goal:
  - -2.258
  - 1.971
obstacles:
- type: box
  center:
  - 1.025
  - 0.708
  size:
  - 0.579
  - 0.498
  yaw: 3.051
- type: box
  center:
  - 2.748
  - 0.543
  size:
  - 1.457
  - 1.344
  yaw: 1.243
- type: box
  center:
  - 1.546
  - -2.593
  size:
  - 0.486
  - 1.529
  yaw: -2.53
- type: circle
  center:
  - -0.417
  - -0.999
  radius: 0.315
- type: box
  center:
  - 0.956
  - 2.015
  size:
  - 0.829
  - 1.377
  yaw: 0.772
- type: circle
  center:
  - 1.967
  - 2.087
  radius: 0.668
- type: circle
  center:
  - 1.069
  - 1.441
  radius: 0.831
- type: circle
  center:
  - -2.561
  - 0.909
  radius: 0.451
