name: a-field-medium-16
robot_radius: 0.3
robots:
- start:
  - -1.419
  - 3.649
  goal:
  - -5.977
  - -0.457
- start:
  - 0.797
  - -2.791
  goal:
  - 5.041
  - 3.361
- start:
  - -4.349
  - -5.142
  goal:
  - -5.351
  - 0.79
- start:
  - -0.33
  - -0.753
  goal:
  - 5.498
  - 1.88
- start:
  - -1.029
  - -5.005
  goal:
  - 5.703
  - -2.59
- start:
  - 5.971
  - -0.539
  goal:
  - -2.331
  - 1.122
- start:
  - -0.964
  - 5.334
  goal:
  - 3.88
  - -5.288
- start:
  - 1.294
  - -1.14
  goal:
  - -0.848
  - 2.426
- start:
  - 2.654
  - -5.974
  goal:
  - -5.539
  - 2.815
- start:
  - 0.584
  - 3.792
  goal:
  - 5.903
  - 5.148
- start:
  - -4.607
  - -1.138
  goal:
  - -2.995
  - 5.903
- start:
  - 3.844
  - -4.105
  goal:
  - 1.366
  - 4.885
- start:
  - 1.223
  - 1.01
  goal:
  - 1.959
  - -4.017
- start:
  - -2.395
  - -5.28
  goal:
  - -3.152
  - 2.753
- start:
  - 5.662
  - -5.577
  goal:
  - 4.369
  - -1.208
- start:
  - 3.582
  - 5.852
  goal:
  - -0.731
  - -3.865
obstacles:
- type: circle
  center:
  - -3.865
  - -3.142
  radius: 0.666
- type: circle
  center:
  - -0.364
  - 4.49
  radius: 0.402
- type: circle
  center:
  - -4.093
  - 1.884
  radius: 0.668
- type: circle
  center:
  - -1.915
  - -3.164
  radius: 0.735
- type: circle
  center:
  - 2.901
  - 2.689
  radius: 0.845
- type: box
  center:
  - 3.206
  - -2.848
  size:
  - 1.311
  - 0.647
  yaw: -2.562
- type: box
  center:
  - -0.085
  - 1.31
  size:
  - 1.578
  - 1.269
  yaw: -2.135
- type: circle
  center:
  - 2.794
  - 1.174
  radius: 0.9
- type: box
  center:
  - 2.877
  - 4.368
  size:
  - 0.802
  - 0.566
  yaw: -1.19
- type: box
  center:
  - -3.313
  - -0.846
  size:
  - 1.068
  - 1.104
  yaw: -1.873
- type: circle
  center:
  - -1.73
  - -0.195
  radius: 0.827
