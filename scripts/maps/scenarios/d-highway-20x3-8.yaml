name: d-highway-20x3-8
robot_radius: 0.3
robots:
- start:
  - -5.555
  - 2.035
  goal:
  - 8.017
  - -1.946
- start:
  - 5.477
  - -0.064
  goal:
  - -6.908
  - -0.121
- start:
  - -6.724
  - -2.023
  goal:
  - 9.265
  - -1.894
- start:
  - 9.323
  - 2.091
  goal:
  - -9.264
  - -1.88
- start:
  - -7.86
  - 0.117
  goal:
  - 7.865
  - -0.138
- start:
  - 7.892
  - 2.017
  goal:
  - -8.023
  - -1.909
- start:
  - -9.3
  - 0.128
  goal:
  - 6.886
  - -1.86
- start:
  - 5.636
  - 1.895
  goal:
  - -6.871
  - 2.018
obstacles:
- type: box
  center:
  - 0.0
  - -3.2
  size:
  - 20.4
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 0.0
  - 3.2
  size:
  - 20.4
  - 0.4
  yaw: 0.0
- type: box
  center:
  - -10.2
  - 0.0
  size:
  - 0.4
  - 6.4
  yaw: 0.0
- type: box
  center:
  - 10.2
  - 0.0
  size:
  - 0.4
  - 6.4
  yaw: 0.0
- type: box
  center:
  - -5.373
  - -1.0
  size:
  - 3.253
  - 0.2
  yaw: 0.0
- type: box
  center:
  - 0.078
  - -1.0
  size:
  - 4.449
  - 0.2
  yaw: 0.0
- type: box
  center:
  - 5.451
  - -1.0
  size:
  - 3.097
  - 0.2
  yaw: 0.0
- type: box
  center:
  - -6.008
  - 1.0
  size:
  - 1.983
  - 0.2
  yaw: 0.0
- type: box
  center:
  - -0.087
  - 1.0
  size:
  - 6.659
  - 0.2
  yaw: 0.0
- type: box
  center:
  - 5.921
  - 1.0
  size:
  - 2.158
  - 0.2
  yaw: 0.0
