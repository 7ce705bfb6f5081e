name: b-twodoors-1.4-8
robot_radius: 0.3
robots:
- start:
  - -4.057
  - -3.63
  goal:
  - 5.245
  - 3.983
- start:
  - -4.499
  - -1.61
  goal:
  - 1.703
  - 1.836
- start:
  - -2.038
  - 1.041
  goal:
  - 4.493
  - 1.745
- start:
  - -3.687
  - 1.888
  goal:
  - 3.503
  - 1.177
- start:
  - 3.43
  - 2.658
  goal:
  - -1.952
  - -2.75
- start:
  - 5.109
  - 0.068
  goal:
  - -4.932
  - 2.09
- start:
  - 3.033
  - -2.467
  goal:
  - -1.657
  - -0.107
- start:
  - 4.424
  - -1.97
  goal:
  - -1.568
  - -4.315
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
  - -3.96
  size:
  - 0.4
  - 2.081
  yaw: 0.0
- type: box
  center:
  - 0.0
  - 0.281
  size:
  - 0.4
  - 3.6
  yaw: 0.0
- type: box
  center:
  - 0.0
  - 4.24
  size:
  - 0.4
  - 1.519
  yaw: 0.0
