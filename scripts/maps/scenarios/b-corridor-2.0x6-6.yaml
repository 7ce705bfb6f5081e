name: b-corridor-2.0x6-6
robot_radius: 0.3
robots:
- start:
  - -6.434
  - -0.832
  goal:
  - 7.446
  - -2.479
- start:
  - -7.477
  - 0.972
  goal:
  - 4.586
  - 1.897
- start:
  - -6.972
  - 3.367
  goal:
  - 5.838
  - 0.904
- start:
  - 5.922
  - -2.498
  goal:
  - -4.31
  - 0.437
- start:
  - 7.37
  - 3.103
  goal:
  - -5.416
  - -2.333
- start:
  - 4.349
  - -1.844
  goal:
  - -6.086
  - 1.155
obstacles:
- type: box
  center:
  - -6.0
  - -4.2
  size:
  - 6.0
  - 0.4
  yaw: 0.0
- type: box
  center:
  - -6.0
  - 4.2
  size:
  - 6.0
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 6.0
  - -4.2
  size:
  - 6.0
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 6.0
  - 4.2
  size:
  - 6.0
  - 0.4
  yaw: 0.0
- type: box
  center:
  - -9.2
  - 0.0
  size:
  - 0.4
  - 8.0
  yaw: 0.0
- type: box
  center:
  - 9.2
  - 0.0
  size:
  - 0.4
  - 8.0
  yaw: 0.0
- type: box
  center:
  - -3.2
  - -2.5
  size:
  - 0.4
  - 3.0
  yaw: 0.0
- type: box
  center:
  - -3.2
  - 2.5
  size:
  - 0.4
  - 3.0
  yaw: 0.0
- type: box
  center:
  - 3.2
  - -2.5
  size:
  - 0.4
  - 3.0
  yaw: 0.0
- type: box
  center:
  - 3.2
  - 2.5
  size:
  - 0.4
  - 3.0
  yaw: 0.0
- type: box
  center:
  - 0.0
  - 1.2
  size:
  - 6.8
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 0.0
  - -1.2
  size:
  - 6.8
  - 0.4
  yaw: 0.0
