name: a-field-dense-16
robot_radius: 0.3
robots:
- start:
  - 3.745
  - 3.586
  goal:
  - 4.745
  - -0.471
- start:
  - -4.348
  - -0.908
  goal:
  - 1.912
  - -2.817
- start:
  - -4.182
  - 4.479
  goal:
  - 1.824
  - 5.13
- start:
  - -3.85
  - -5.636
  goal:
  - -0.406
  - -3.515
- start:
  - 4.303
  - -4.07
  goal:
  - 5.073
  - 5.35
- start:
  - 5.173
  - -2.858
  goal:
  - -3.125
  - -0.975
- start:
  - -1.552
  - -2.057
  goal:
  - 2.299
  - 3.384
- start:
  - 1.352
  - 0.537
  goal:
  - 5.86
  - -1.193
- start:
  - 5.527
  - 0.522
  goal:
  - -0.704
  - 5.047
- start:
  - 2.153
  - 2.259
  goal:
  - -5.212
  - -5.042
- start:
  - -2.735
  - -3.839
  goal:
  - -4.356
  - -2.768
- start:
  - 5.459
  - 2.699
  goal:
  - 2.824
  - -2.196
- start:
  - -5.588
  - 5.779
  goal:
  - -1.088
  - -5.667
- start:
  - -5.898
  - -2.82
  goal:
  - 2.714
  - 5.829
- start:
  - 5.008
  - -5.035
  goal:
  - -4.707
  - 0.74
- start:
  - -3.849
  - 3.416
  goal:
  - -0.132
  - 3.909
obstacles:
- type: circle
  center:
  - 1.641
  - -4.016
  radius: 0.411
- type: box
  center:
  - -2.917
  - 2.809
  size:
  - 0.732
  - 1.384
  yaw: 2.45
- type: box
  center:
  - 0.117
  - -2.295
  size:
  - 0.657
  - 1.29
  yaw: 0.816
- type: box
  center:
  - 3.847
  - -2.413
  size:
  - 1.022
  - 0.678
  yaw: -2.099
- type: circle
  center:
  - -0.02
  - 0.745
  radius: 0.309
- type: box
  center:
  - -0.26
  - 2.054
  size:
  - 1.151
  - 1.501
  yaw: 2.291
- type: box
  center:
  - -2.537
  - 3.295
  size:
  - 0.733
  - 1.356
  yaw: 2.295
- type: circle
  center:
  - -1.805
  - 0.243
  radius: 0.65
- type: circle
  center:
  - -2.359
  - 2.385
  radius: 0.488
- type: circle
  center:
  - -4.37
  - -4.207
  radius: 0.581
- type: circle
  center:
  - -3.351
  - -2.182
  radius: 0.529
- type: box
  center:
  - 0.683
  - -0.654
  size:
  - 1.14
  - 0.719
  yaw: 1.954
- type: box
  center:
  - -0.005
  - 2.329
  size:
  - 0.925
  - 0.875
  yaw: -3.002
- type: box
  center:
  - -0.276
  - 1.112
  size:
  - 0.922
  - 0.983
  yaw: 0.12
- type: circle
  center:
  - -0.823
  - 0.709
  radius: 0.593
- type: circle
  center:
  - 0.991
  - 2.195
  radius: 0.482
- type: circle
  center:
  - -4.447
  - 2.308
  radius: 0.594
- type: box
  center:
  - -1.761
  - 3.067
  size:
  - 0.783
  - 1.477
  yaw: -1.021
