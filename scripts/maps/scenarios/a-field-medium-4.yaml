name: a-field-medium-4
robot_radius: 0.3
robots:
- start:
  - 3.727
  - -2.138
  goal:
  - 1.31
  - -3.487
- start:
  - 2.195
  - 4.49
  goal:
  - 0.071
  - 4.479
- start:
  - 4.15
  - -3.172
  goal:
  - 1.925
  - 3.167
- start:
  - -2.009
  - 4.062
  goal:
  - 3.986
  - 2.801
obstacles:
- type: box
  center:
  - 3.013
  - 0.087
  size:
  - 1.003
  - 0.688
  yaw: 2.365
- type: circle
  center:
  - -3.018
  - 1.418
  radius: 0.567
- type: circle
  center:
  - 0.173
  - -1.647
  radius: 0.682
- type: circle
  center:
  - -0.07
  - 0.981
  radius: 0.728
- type: box
  center:
  - 1.415
  - -0.81
  size:
  - 1.412
  - 0.962
  yaw: 2.01
- type: box
  center:
  - -0.831
  - 0.875
  size:
  - 1.337
  - 1.261
  yaw: 2.85
- type: circle
  center:
  - -1.222
  - -1.967
  radius: 0.798
- type: circle
  center:
  - -1.202
  - -0.563
  radius: 0.633
