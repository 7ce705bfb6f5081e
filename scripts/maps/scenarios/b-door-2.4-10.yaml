name: b-door-2.4-10
robot_radius: 0.3
robots:
- start:
  - -4.049
  - -0.496
  goal:
  - 2.268
  - -2.143
- start:
  - -2.219
  - 1.65
  goal:
  - 3.709
  - 2.98
- start:
  - -3.202
  - 2.963
  goal:
  - 2.36
  - 2.463
- start:
  - -4.572
  - 3.648
  goal:
  - 4.117
  - -0.505
- start:
  - -4.932
  - 1.773
  goal:
  - 5.389
  - 0.122
- start:
  - 4.183
  - 0.776
  goal:
  - -2.672
  - -0.045
- start:
  - 1.977
  - 0.464
  goal:
  - -5.285
  - 0.478
- start:
  - 1.668
  - -4.391
  goal:
  - -1.744
  - 3.908
- start:
  - 3.967
  - -2.504
  goal:
  - -4.727
  - -2.228
- start:
  - 5.069
  - -2.799
  goal:
  - -1.561
  - 0.493
obstacles:
- type: box
  center:
  - 0.0
  - -5.2
  size:
  - 12.4
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 0.0
  - 5.2
  size:
  - 12.4
  - 0.4
  yaw: 0.0
- type: box
  center:
  - -6.2
  - 0.0
  size:
  - 0.4
  - 10.4
  yaw: 0.0
- type: box
  center:
  - 6.2
  - 0.0
  size:
  - 0.4
  - 10.4
  yaw: 0.0
- type: box
  center:
  - 0.0
  - -3.1
  size:
  - 0.4
  - 3.8
  yaw: 0.0
- type: box
  center:
  - 0.0
  - 3.1
  size:
  - 0.4
  - 3.8
  yaw: 0.0
