name: b-bottleneck-1.2-6
robot_radius: 0.3
robots:
- start:
  - -3.372
  - -2.811
  goal:
  - 5.534
  - 3.171
- start:
  - -3.353
  - 3.672
  goal:
  - 5.819
  - -2.405
- start:
  - -5.277
  - 2.289
  goal:
  - 4.458
  - -2.205
- start:
  - -4.407
  - 4.194
  goal:
  - 4.946
  - 1.978
- start:
  - -5.341
  - -2.073
  goal:
  - 3.637
  - 1.939
- start:
  - -3.561
  - -1.665
  goal:
  - 3.92
  - -0.809
obstacles:
- type: box
  center:
  - 0.0
  - -5.2
  size:
  - 14.4
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 0.0
  - 5.2
  size:
  - 14.4
  - 0.4
  yaw: 0.0
- type: box
  center:
  - -7.2
  - 0.0
  size:
  - 0.4
  - 10.4
  yaw: 0.0
- type: box
  center:
  - 7.2
  - 0.0
  size:
  - 0.4
  - 10.4
  yaw: 0.0
- type: box
  center:
  - -0.5
  - 2.9
  size:
  - 5.561
  - 0.4
  yaw: -0.951
- type: box
  center:
  - -0.5
  - -2.9
  size:
  - 5.561
  - 0.4
  yaw: 0.951
