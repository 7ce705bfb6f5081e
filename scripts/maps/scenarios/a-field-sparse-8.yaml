name: a-field-sparse-8
robot_radius: 0.3
robots:
- start:
  - 3.41
  - 3.182
  goal:
  - -4.651
  - 1.446
- start:
  - 4.698
  - 3.403
  goal:
  - 4.803
  - -4.526
- start:
  - -2.549
  - 0.675
  goal:
  - 4.076
  - -3.442
- start:
  - -1.306
  - -0.301
  goal:
  - 1.752
  - -4.747
- start:
  - 0.178
  - 4.019
  goal:
  - 1.618
  - 1.495
- start:
  - -4.069
  - -4.087
  goal:
  - -1.413
  - 4.254
- start:
  - -2.842
  - 1.991
  goal:
  - 3.524
  - 4.919
- start:
  - -0.418
  - 2.745
  goal:
  - -2.73
  - 3.704
obstacles:
- type: box
  center:
  - 3.105
  - -0.984
  size:
  - 1.11
  - 0.753
  yaw: 2.656
- type: box
  center:
  - 2.585
  - -0.951
  size:
  - 0.669
  - 1.367
  yaw: 1.137
- type: box
  center:
  - -0.203
  - -3.284
  size:
  - 1.088
  - 0.868
  yaw: -0.913
- type: box
  center:
  - 1.064
  - -1.071
  size:
  - 0.845
  - 0.466
  yaw: -1.568
