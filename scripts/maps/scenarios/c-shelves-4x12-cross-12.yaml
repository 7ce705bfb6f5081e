name: c-shelves-4x12-cross-12
robot_radius: 0.3
robots:
- start:
  - -7.426
  - -0.464
  goal:
  - -1.178
  - -3.0
- start:
  - -7.46
  - -2.289
  goal:
  - 1.919
  - 6.0
- start:
  - -8.32
  - 2.427
  goal:
  - 4.187
  - 3.0
- start:
  - -7.186
  - -3.476
  goal:
  - -0.594
  - 6.0
- start:
  - -7.537
  - 6.087
  goal:
  - -5.117
  - -3.0
- start:
  - -6.919
  - 2.805
  goal:
  - -0.46
  - 3.0
- start:
  - -2.363
  - 0.0
  goal:
  - 7.645
  - 5.603
- start:
  - 1.619
  - 3.0
  goal:
  - 7.931
  - -3.087
- start:
  - 3.739
  - -6.0
  goal:
  - 7.802
  - 2.83
- start:
  - 0.892
  - 0.0
  goal:
  - 6.801
  - 2.322
- start:
  - -0.857
  - 0.0
  goal:
  - 7.505
  - -4.47
- start:
  - 5.31
  - -3.0
  goal:
  - 8.078
  - 0.789
obstacles:
- type: box
  center:
  - 0.0
  - -7.2
  size:
  - 18.4
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 0.0
  - 7.2
  size:
  - 18.4
  - 0.4
  yaw: 0.0
- type: box
  center:
  - -9.2
  - 0.0
  size:
  - 0.4
  - 14.4
  yaw: 0.0
- type: box
  center:
  - 9.2
  - 0.0
  size:
  - 0.4
  - 14.4
  yaw: 0.0
- type: box
  center:
  - -3.5
  - -4.5
  size:
  - 5.0
  - 1.0
  yaw: 0.0
- type: box
  center:
  - 3.5
  - -4.5
  size:
  - 5.0
  - 1.0
  yaw: 0.0
- type: box
  center:
  - -3.5
  - -1.5
  size:
  - 5.0
  - 1.0
  yaw: 0.0
- type: box
  center:
  - 3.5
  - -1.5
  size:
  - 5.0
  - 1.0
  yaw: 0.0
- type: box
  center:
  - -3.5
  - 1.5
  size:
  - 5.0
  - 1.0
  yaw: 0.0
- type: box
  center:
  - 3.5
  - 1.5
  size:
  - 5.0
  - 1.0
  yaw: 0.0
- type: box
  center:
  - -3.5
  - 4.5
  size:
  - 5.0
  - 1.0
  yaw: 0.0
- type: box
  center:
  - 3.5
  - 4.5
  size:
  - 5.0
  - 1.0
  yaw: 0.0
