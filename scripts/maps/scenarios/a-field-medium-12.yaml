name: a-field-medium-12
robot_radius: 0.3
robots:
- start:
  - 2.6
  - 3.116
  goal:
  - -2.52
  - -0.917
- start:
  - 0.142
  - 2.985
  goal:
  - 4.594
  - -3.457
- start:
  - 0.988
  - -4.625
  goal:
  - 0.367
  - -1.34
- start:
  - 1.335
  - 4.814
  goal:
  - -1.183
  - 5.163
- start:
  - -5.297
  - 3.99
  goal:
  - -4.704
  - -2.38
- start:
  - -0.197
  - -5.427
  goal:
  - -4.017
  - -5.535
- start:
  - -1.594
  - 1.961
  goal:
  - -0.57
  - 1.405
- start:
  - 5.89
  - 5.85
  goal:
  - 3.698
  - 1.751
- start:
  - -2.109
  - 0.974
  goal:
  - 3.674
  - -5.955
- start:
  - -3.743
  - 0.743
  goal:
  - 5.833
  - -1.45
- start:
  - -2.404
  - -3.56
  goal:
  - 0.961
  - 5.919
- start:
  - -5.94
  - 2.216
  goal:
  - -3.456
  - 5.118
obstacles:
- type: box
  center:
  - -3.452
  - 3.097
  size:
  - 0.421
  - 0.492
  yaw: -0.022
- type: circle
  center:
  - 2.944
  - -2.143
  radius: 0.733
- type: box
  center:
  - -4.055
  - 2.898
  size:
  - 1.353
  - 1.581
  yaw: 0.059
- type: box
  center:
  - -2.805
  - 2.801
  size:
  - 1.318
  - 0.533
  yaw: -1.097
- type: circle
  center:
  - -2.468
  - 2.355
  radius: 0.321
- type: circle
  center:
  - -0.134
  - -0.066
  radius: 0.633
- type: circle
  center:
  - 1.56
  - 0.59
  radius: 0.313
- type: circle
  center:
  - 1.976
  - -2.171
  radius: 0.774
- type: circle
  center:
  - -2.961
  - 3.379
  radius: 0.864
- type: box
  center:
  - 4.383
  - 4.322
  size:
  - 0.71
  - 1.258
  yaw: 0.229
- type: box
  center:
  - 1.873
  - -1.131
  size:
  - 0.967
  - 0.884
  yaw: -0.623
