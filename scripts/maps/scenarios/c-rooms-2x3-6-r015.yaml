name: c-rooms-2x3-6-r015
robot_radius: 0.15
robots:
- start:
  - -3.917
  - -2.964
  goal:
  - 0.802
  - 3.122
- start:
  - -0.399
  - -1.861
  goal:
  - 3.599
  - -3.44
- start:
  - 4.987
  - -2.538
  goal:
  - -0.293
  - -3.366
- start:
  - -3.426
  - 0.765
  goal:
  - -0.623
  - 3.2
- start:
  - -4.478
  - 1.592
  goal:
  - 3.796
  - 1.026
- start:
  - -2.924
  - -3.249
  goal:
  - 4.6
  - -3.418
obstacles:
- type: box
  center:
  - 0.0
  - -4.2
  size:
  - 12.4
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 0.0
  - 4.2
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
  - 8.4
  yaw: 0.0
- type: box
  center:
  - 6.2
  - 0.0
  size:
  - 0.4
  - 8.4
  yaw: 0.0
- type: box
  center:
  - -2.0
  - -3.17
  size:
  - 0.4
  - 1.659
  yaw: 0.0
- type: box
  center:
  - -2.0
  - -0.309
  size:
  - 0.4
  - 2.464
  yaw: 0.0
- type: box
  center:
  - -2.0
  - 2.862
  size:
  - 0.4
  - 2.276
  yaw: 0.0
- type: box
  center:
  - 2.0
  - -3.102
  size:
  - 0.4
  - 1.796
  yaw: 0.0
- type: box
  center:
  - 2.0
  - -0.036
  size:
  - 0.4
  - 2.737
  yaw: 0.0
- type: box
  center:
  - 2.0
  - 3.067
  size:
  - 0.4
  - 1.867
  yaw: 0.0
- type: box
  center:
  - -5.517
  - 0.0
  size:
  - 0.967
  - 0.4
  yaw: 0.0
- type: box
  center:
  - -2.194
  - 0.0
  size:
  - 4.079
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 2.0
  - 0.0
  size:
  - 2.708
  - 0.4
  yaw: 0.0
- type: box
  center:
  - 5.077
  - 0.0
  size:
  - 1.846
  - 0.4
  yaw: 0.0
