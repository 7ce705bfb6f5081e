name: a-field-sparse-12
robot_radius: 0.3
robots:
- start:
  - 0.294
  - -0.072
  goal:
  - 3.639
  - -1.466
- start:
  - 0.46
  - 5.725
  goal:
  - 3.347
  - -5.062
- start:
  - 5.744
  - -2.452
  goal:
  - -2.175
  - 3.841
- start:
  - -5.102
  - -2.497
  goal:
  - -4.587
  - -5.532
- start:
  - 3.762
  - -2.834
  goal:
  - 3.966
  - 4.817
- start:
  - -4.293
  - 1.247
  goal:
  - 4.694
  - 0.369
- start:
  - 2.29
  - -3.914
  goal:
  - -4.624
  - -1.492
- start:
  - -5.303
  - -4.034
  goal:
  - -0.711
  - 4.208
- start:
  - -3.164
  - -1.664
  goal:
  - 1.332
  - -5.219
- start:
  - -1.809
  - 1.61
  goal:
  - 1.908
  - 4.096
- start:
  - 1.955
  - -2.608
  goal:
  - -5.002
  - 5.015
- start:
  - 5.962
  - -0.904
  goal:
  - -5.232
  - 2.31
obstacles:
- type: box
  center:
  - -3.06
  - 0.773
  size:
  - 0.757
  - 1.222
  yaw: -0.227
- type: box
  center:
  - 3.522
  - 0.584
  size:
  - 0.691
  - 0.531
  yaw: -0.97
- type: box
  center:
  - 2.513
  - 0.357
  size:
  - 1.593
  - 1.507
  yaw: -2.122
- type: box
  center:
  - 0.811
  - 2.031
  size:
  - 0.576
  - 1.135
  yaw: -2.802
- type: circle
  center:
  - 2.188
  - 0.657
  radius: 0.368
