name: d-highway-25x3-10-r045
robot_radius: 0.45
robots:
- start:
  - -10.516
  - -0.108
  goal:
  - 6.867
  - 2.31
- start:
  - 10.581
  - -2.362
  goal:
  - -10.361
  - 2.265
- start:
  - -8.124
  - -2.511
  goal:
  - 9.362
  - -2.452
- start:
  - 8.105
  - 2.546
  goal:
  - -11.636
  - -0.123
- start:
  - -6.972
  - -0.1
  goal:
  - 6.864
  - -2.498
- start:
  - 7.971
  - -0.126
  goal:
  - -6.842
  - -2.471
- start:
  - -11.726
  - -2.307
  goal:
  - 11.627
  - -2.456
- start:
  - 10.386
  - -0.045
  goal:
  - -11.791
  - 2.353
- start:
  - -8.109
  - 2.543
  goal:
  - 10.355
  - 2.281
- start:
  - 11.83
  - 2.32
  goal:
  - -10.573
  - -2.277
obstacles:
- type: box
  center:
  - 0.0
  - -3.8
  size:
  - 25.4
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 0.0
  - 3.8
  size:
  - 25.4
  - 0.4
  yaw: 0.0
- type: box
  center:
  - -12.7
  - 0.0
  size:
  - 0.4
  - 7.6
  yaw: 0.0
- type: box
  center:
  - 12.7
  - 0.0
  size:
  - 0.4
  - 7.6
  yaw: 0.0
- type: box
  center:
  - -7.077
  - -1.2
  size:
  - 4.845
  - 0.2
  yaw: 0.0
- type: box
  center:
  - 0.426
  - -1.2
  size:
  - 6.962
  - 0.2
  yaw: 0.0
- type: box
  center:
  - 7.504
  - -1.2
  size:
  - 3.993
  - 0.2
  yaw: 0.0
- type: box
  center:
  - -6.785
  - 1.2
  size:
  - 5.431
  - 0.2
  yaw: 0.0
- type: box
  center:
  - 0.118
  - 1.2
  size:
  - 5.173
  - 0.2
  yaw: 0.0
- type: box
  center:
  - 6.902
  - 1.2
  size:
  - 5.196
  - 0.2
  yaw: 0.0
