name: a-field-dense-4
robot_radius: 0.3
robots:
- start:
  - -0.36
  - 1.576
  goal:
  - -4.748
  - -2.546
- start:
  - -4.704
  - 2.44
  goal:
  - -2.233
  - -0.406
- start:
  - 3.475
  - -0.436
  goal:
  - 0.34
  - 3.08
- start:
  - -4.901
  - -4.78
  goal:
  - -3.561
  - -4.757
obstacles:
- type: circle
  center:
  - 2.476
  - -3.101
  radius: 0.692
- type: box
  center:
  - 0.544
  - 0.438
  size:
  - 0.848
  - 1.575
  yaw: 0.909
- type: circle
  center:
  - -3.271
  - -0.197
  radius: 0.417
- type: box
  center:
  - 0.42
  - -0.977
  size:
  - 0.499
  - 0.545
  yaw: 2.352
- type: circle
  center:
  - -2.53
  - -2.311
  radius: 0.431
- type: box
  center:
  - 2.757
  - 0.749
  size:
  - 0.877
  - 1.33
  yaw: -0.812
- type: box
  center:
  - -2.693
  - 2.912
  size:
  - 0.763
  - 0.429
  yaw: -2.266
- type: circle
  center:
  - -0.758
  - -1.726
  radius: 0.449
- type: box
  center:
  - -2.205
  - -2.223
  size:
  - 1.086
  - 1.358
  yaw: 2.451
- type: box
  center:
  - 2.48
  - 1.194
  size:
  - 0.549
  - 1.1
  yaw: -0.376
- type: box
  center:
  - -1.522
  - 3.383
  size:
  - 1.371
  - 0.841
  yaw: -0.977
- type: box
  center:
  - -0.929
  - -2.964
  size:
  - 1.22
  - 1.211
  yaw: 1.322
- type: box
  center:
  - -2.161
  - 0.688
  size:
  - 0.929
  - 1.44
  yaw: 1.667
