name: c-rooms-2x2-8
robot_radius: 0.3
robots:
- start:
  - 2.691
  - 1.632
  goal:
  - -2.314
  - -1.106
- start:
  - -2.811
  - -3.211
  goal:
  - 2.943
  - -2.007
- start:
  - 1.806
  - -2.242
  goal:
  - -1.047
  - 2.978
- start:
  - -2.107
  - -2.318
  goal:
  - 3.377
  - -3.131
- start:
  - -3.374
  - 1.047
  goal:
  - -2.138
  - 2.659
- start:
  - 0.694
  - 1.65
  goal:
  - 0.964
  - -3.318
- start:
  - -0.918
  - -1.544
  goal:
  - 0.847
  - -0.828
- start:
  - 1.785
  - 2.438
  goal:
  - -3.322
  - 2.597
obstacles:
- type: box
  center:
  - 0.0
  - -4.2
  size:
  - 8.4
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 0.0
  - 4.2
  size:
  - 8.4
  - 0.4
  yaw: 0.0
- type: box
  center:
  - -4.2
  - 0.0
  size:
  - 0.4
  - 8.4
  yaw: 0.0
- type: box
  center:
  - 4.2
  - 0.0
  size:
  - 0.4
  - 8.4
  yaw: 0.0
- type: box
  center:
  - 0.0
  - -3.379
  size:
  - 0.4
  - 1.241
  yaw: 0.0
- type: box
  center:
  - 0.0
  - -0.319
  size:
  - 0.4
  - 2.479
  yaw: 0.0
- type: box
  center:
  - 0.0
  - 3.06
  size:
  - 0.4
  - 1.88
  yaw: 0.0
- type: box
  center:
  - -3.422
  - 0.0
  size:
  - 1.156
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 0.22
  - 0.0
  size:
  - 3.727
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 3.641
  - 0.0
  size:
  - 0.717
  - 0.4
  yaw: 0.0
