name: c-shelves-3x6-6
robot_radius: 0.3
robots:
- start:
  - -4.618
  - 4.205
  goal:
  - -0.682
  - -1.4
- start:
  - -4.359
  - 1.688
  goal:
  - -0.291
  - -4.2
- start:
  - -5.068
  - -2.336
  goal:
  - -0.185
  - 4.2
- start:
  - 2.418
  - -4.2
  goal:
  - 4.502
  - -4.378
- start:
  - -1.299
  - 1.4
  goal:
  - 4.592
  - 1.074
- start:
  - 2.479
  - 1.4
  goal:
  - 4.019
  - -1.742
obstacles:
- type: box
  center:
  - 0.0
  - -5.3
  size:
  - 12.4
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 0.0
  - 5.3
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
  - 10.6
  yaw: 0.0
- type: box
  center:
  - 6.2
  - 0.0
  size:
  - 0.4
  - 10.6
  yaw: 0.0
- type: box
  center:
  - 0.0
  - -2.8
  size:
  - 6.0
  - 1.0
  yaw: 0.0
- type: box
  center:
  - 0.0
  - 0.0
  size:
  - 6.0
  - 1.0
  yaw: 0.0
- type: box
  center:
  - 0.0
  - 2.8
  size:
  - 6.0
  - 1.0
  yaw: 0.0
