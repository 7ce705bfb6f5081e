name: a-field-dense-12
robot_radius: 0.3
robots:
- start:
  - 1.342
  - 4.861
  goal:
  - 1.839
  - 3.336
- start:
  - 5.731
  - -2.699
  goal:
  - 2.707
  - 5.773
- start:
  - -5.579
  - -2.841
  goal:
  - -5.866
  - -5.694
- start:
  - -0.096
  - -4.473
  goal:
  - -4.093
  - 4.933
- start:
  - 0.837
  - -1.464
  goal:
  - -1.002
  - 4.816
- start:
  - 4.27
  - 0.291
  goal:
  - -3.715
  - -5.102
- start:
  - 0.22
  - 3.653
  goal:
  - 0.043
  - -0.496
- start:
  - 0.131
  - 5.195
  goal:
  - -2.767
  - -3.154
- start:
  - 3.462
  - 4.375
  goal:
  - 4.046
  - 1.749
- start:
  - -2.782
  - 4.24
  goal:
  - 5.368
  - 1.021
- start:
  - -4.532
  - -2.382
  goal:
  - -1.432
  - -5.747
- start:
  - -5.043
  - 5.51
  goal:
  - -4.361
  - -3.825
obstacles:
- type: circle
  center:
  - 2.928
  - -2.919
  radius: 0.426
- type: box
  center:
  - 2.903
  - 0.049
  size:
  - 0.49
  - 1.488
  yaw: 2.669
- type: box
  center:
  - -4.212
  - 1.221
  size:
  - 0.57
  - 1.412
  yaw: 0.025
- type: circle
  center:
  - -2.261
  - 0.707
  radius: 0.35
- type: circle
  center:
  - 1.035
  - 0.715
  radius: 0.84
- type: circle
  center:
  - -1.881
  - 3.013
  radius: 0.798
- type: box
  center:
  - -4.189
  - 2.605
  size:
  - 1.027
  - 0.827
  yaw: -0.853
- type: circle
  center:
  - -1.02
  - -1.532
  radius: 0.671
- type: box
  center:
  - -1.112
  - -4.246
  size:
  - 1.577
  - 0.805
  yaw: -1.693
- type: box
  center:
  - -0.533
  - -3.079
  size:
  - 0.529
  - 1.378
  yaw: -1.378
- type: box
  center:
  - -3.778
  - 2.071
  size:
  - 0.62
  - 1.112
  yaw: 2.475
- type: circle
  center:
  - 2.893
  - -0.244
  radius: 0.602
- type: box
  center:
  - 1.136
  - 0.443
  size:
  - 0.899
  - 1.274
  yaw: 1.379
- type: box
  center:
  - -4.305
  - 0.184
  size:
  - 1.447
  - 0.943
  yaw: -1.472
- type: box
  center:
  - -3.565
  - 1.672
  size:
  - 1.177
  - 1.041
  yaw: -0.55
- type: box
  center:
  - 2.01
  - -3.788
  size:
  - 0.921
  - 0.819
  yaw: 1.414
- type: box
  center:
  - -1.949
  - 0.172
  size:
  - 1.579
  - 1.335
  yaw: 1.351
- type: circle
  center:
  - -3.756
  - 0.42
  radius: 0.695
