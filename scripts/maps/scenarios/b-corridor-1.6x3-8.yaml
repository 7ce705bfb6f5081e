name: b-corridor-1.6x3-8
robot_radius: 0.3
robots:
- start:
  - -4.381
  - -1.394
  goal:
  - 4.557
  - 0.384
- start:
  - -4.778
  - 1.948
  goal:
  - 4.239
  - -3.346
- start:
  - -6.137
  - -2.449
  goal:
  - 5.766
  - 1.289
- start:
  - -2.522
  - 0.916
  goal:
  - 5.943
  - -1.276
- start:
  - 3.878
  - -1.307
  goal:
  - -5.852
  - 1.682
- start:
  - 3.283
  - -2.31
  goal:
  - -3.299
  - 3.376
- start:
  - 5.696
  - -2.48
  goal:
  - -4.297
  - 0.363
- start:
  - 3.923
  - 1.605
  goal:
  - -5.143
  - 3.232
obstacles:
- type: box
  center:
  - -4.5
  - -4.2
  size:
  - 6.0
  - 0.4
  yaw: 0.0
- type: box
  center:
  - -4.5
  - 4.2
  size:
  - 6.0
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 4.5
  - -4.2
  size:
  - 6.0
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 4.5
  - 4.2
  size:
  - 6.0
  - 0.4
  yaw: 0.0
- type: box
  center:
  - -7.7
  - 0.0
  size:
  - 0.4
  - 8.0
  yaw: 0.0
- type: box
  center:
  - 7.7
  - 0.0
  size:
  - 0.4
  - 8.0
  yaw: 0.0
- type: box
  center:
  - -1.7
  - -2.4
  size:
  - 0.4
  - 3.2
  yaw: 0.0
- type: box
  center:
  - -1.7
  - 2.4
  size:
  - 0.4
  - 3.2
  yaw: 0.0
- type: box
  center:
  - 1.7
  - -2.4
  size:
  - 0.4
  - 3.2
  yaw: 0.0
- type: box
  center:
  - 1.7
  - 2.4
  size:
  - 0.4
  - 3.2
  yaw: 0.0
- type: box
  center:
  - 0.0
  - 1.0
  size:
  - 3.8
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 0.0
  - -1.0
  size:
  - 3.8
  - 0.4
  yaw: 0.0
