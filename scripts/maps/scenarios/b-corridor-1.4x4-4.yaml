name: b-corridor-1.4x4-4
robot_radius: 0.3
robots:
- start:
  - -4.224
  - 1.249
  goal:
  - 6.236
  - -0.779
- start:
  - -5.574
  - 0.794
  goal:
  - 7.321
  - -2.778
- start:
  - 7.056
  - 2.523
  goal:
  - -7.332
  - 0.45
- start:
  - 6.105
  - -3.078
  goal:
  - -6.064
  - 2.978
obstacles:
- type: box
  center:
  - -5.0
  - -4.2
  size:
  - 6.0
  - 0.4
  yaw: 0.0
- type: box
  center:
  - -5.0
  - 4.2
  size:
  - 6.0
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 5.0
  - -4.2
  size:
  - 6.0
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 5.0
  - 4.2
  size:
  - 6.0
  - 0.4
  yaw: 0.0
- type: box
  center:
  - -8.2
  - 0.0
  size:
  - 0.4
  - 8.0
  yaw: 0.0
- type: box
  center:
  - 8.2
  - 0.0
  size:
  - 0.4
  - 8.0
  yaw: 0.0
- type: box
  center:
  - -2.2
  - -2.35
  size:
  - 0.4
  - 3.3
  yaw: 0.0
- type: box
  center:
  - -2.2
  - 2.35
  size:
  - 0.4
  - 3.3
  yaw: 0.0
- type: box
  center:
  - 2.2
  - -2.35
  size:
  - 0.4
  - 3.3
  yaw: 0.0
- type: box
  center:
  - 2.2
  - 2.35
  size:
  - 0.4
  - 3.3
  yaw: 0.0
- type: box
  center:
  - 0.0
  - 0.9
  size:
  - 4.8
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 0.0
  - -0.9
  size:
  - 4.8
  - 0.4
  yaw: 0.0
