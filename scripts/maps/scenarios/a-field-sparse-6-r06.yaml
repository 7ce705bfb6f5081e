name: a-field-sparse-6-r06
robot_radius: 0.6
robots:
- start:
  - 2.88
  - -0.925
  goal:
  - 2.473
  - 4.383
- start:
  - 0.068
  - -2.271
  goal:
  - -3.323
  - 0.322
- start:
  - -2.862
  - -3.3
  goal:
  - 2.301
  - 1.122
- start:
  - 4.275
  - 3.257
  goal:
  - 4.793
  - -1.726
- start:
  - -0.261
  - -4.048
  goal:
  - -3.655
  - 3.827
- start:
  - -0.02
  - 0.006
  goal:
  - 4.768
  - -4.679
obstacles:
- type: box
  center:
  - -2.502
  - 2.133
  size:
  - 1.459
  - 1.403
  yaw: 0.69
- type: box
  center:
  - 0.267
  - 3.084
  size:
  - 0.749
  - 1.584
  yaw: 2.936
- type: box
  center:
  - -2.053
  - 3.407
  size:
  - 0.645
  - 1.31
  yaw: -1.859
- type: box
  center:
  - 3.156
  - -3.459
  size:
  - 1.141
  - 0.673
  yaw: 1.904
