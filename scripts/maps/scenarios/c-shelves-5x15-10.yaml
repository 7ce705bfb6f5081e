name: c-shelves-5x15-10
robot_radius: 0.3
robots:
- start:
  - -9.066
  - -2.211
  goal:
  - -6.941
  - -1.5
- start:
  - -9.044
  - -7.67
  goal:
  - -0.126
  - -7.5
- start:
  - -9.062
  - -3.978
  goal:
  - -1.566
  - 7.5
- start:
  - -9.507
  - -1.033
  goal:
  - 1.812
  - 1.5
- start:
  - -8.503
  - -0.539
  goal:
  - 2.09
  - -1.5
- start:
  - 0.414
  - -1.5
  goal:
  - 9.812
  - -4.895
- start:
  - -4.591
  - -4.5
  goal:
  - 9.467
  - -6.684
- start:
  - -1.912
  - -7.5
  goal:
  - 8.356
  - 5.87
- start:
  - 4.355
  - -7.5
  goal:
  - 9.61
  - 5.752
- start:
  - 3.781
  - 4.5
  goal:
  - 9.253
  - 4.813
obstacles:
- type: box
  center:
  - 0.0
  - -8.7
  size:
  - 21.4
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 0.0
  - 8.7
  size:
  - 21.4
  - 0.4
  yaw: 0.0
- type: box
  center:
  - -10.7
  - 0.0
  size:
  - 0.4
  - 17.4
  yaw: 0.0
- type: box
  center:
  - 10.7
  - 0.0
  size:
  - 0.4
  - 17.4
  yaw: 0.0
- type: box
  center:
  - 0.0
  - -6.0
  size:
  - 15.0
  - 1.0
  yaw: 0.0
- type: box
  center:
  - 0.0
  - -3.0
  size:
  - 15.0
  - 1.0
  yaw: 0.0
- type: box
  center:
  - 0.0
  - 0.0
  size:
  - 15.0
  - 1.0
  yaw: 0.0
- type: box
  center:
  - 0.0
  - 3.0
  size:
  - 15.0
  - 1.0
  yaw: 0.0
- type: box
  center:
  - 0.0
  - 6.0
  size:
  - 15.0
  - 1.0
  yaw: 0.0
