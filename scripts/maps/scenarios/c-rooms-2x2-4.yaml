name: c-rooms-2x2-4
robot_radius: 0.3
robots:
- start:
  - 1.773
  - 2.319
  goal:
  - -0.899
  - 2.966
- start:
  - 2.843
  - 2.987
  goal:
  - 2.432
  - -1.613
- start:
  - 2.072
  - 1.003
  goal:
  - -1.672
  - -3.319
- start:
  - 2.648
  - -2.795
  goal:
  - -0.813
  - -0.972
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
  - -3.164
  size:
  - 0.4
  - 1.673
  yaw: 0.0
- type: box
  center:
  - 0.0
  - 0.184
  size:
  - 0.4
  - 2.623
  yaw: 0.0
- type: box
  center:
  - 0.0
  - 3.348
  size:
  - 0.4
  - 1.304
  yaw: 0.0
- type: box
  center:
  - -3.396
  - 0.0
  size:
  - 1.208
  - 0.4
  yaw: 0.0
- type: box
  center:
  - -0.295
  - 0.0
  size:
  - 2.595
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 3.101
  - 0.0
  size:
  - 1.797
  - 0.4
  yaw: 0.0
