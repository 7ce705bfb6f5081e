name: a-field-sparse-4
robot_radius: 0.3
robots:
- start:
  - -1.064
  - -1.781
  goal:
  - 1.255
  - -4.176
- start:
  - 3.622
  - 2.993
  goal:
  - -2.254
  - 1.561
- start:
  - 1.914
  - -0.915
  goal:
  - -4.853
  - 3.345
- start:
  - -1.102
  - -3.684
  goal:
  - -4.276
  - 0.241
obstacles:
- type: circle
  center:
  - 2.345
  - 0.676
  radius: 0.326
- type: box
  center:
  - 3.316
  - 0.675
  size:
  - 1.492
  - 1.226
  yaw: -1.948
- type: box
  center:
  - 3.37
  - -1.507
  size:
  - 1.097
  - 1.12
  yaw: 0.221
- type: box
  center:
  - 3.47
  - 0.014
  size:
  - 0.993
  - 1.597
  yaw: 3.007
