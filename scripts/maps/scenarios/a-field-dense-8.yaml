name: a-field-dense-8
robot_radius: 0.3
robots:
- start:
  - -1.763
  - 4.911
  goal:
  - 4.194
  - 1.138
- start:
  - -3.387
  - -3.582
  goal:
  - 4.016
  - -0.482
- start:
  - -4.464
  - 0.412
  goal:
  - -4.948
  - 3.463
- start:
  - -4.112
  - -2.374
  goal:
  - 3.976
  - -1.988
- start:
  - 2.409
  - 3.077
  goal:
  - -1.556
  - -1.533
- start:
  - 1.841
  - -4.821
  goal:
  - 4.275
  - 2.568
- start:
  - -3.063
  - 0.047
  goal:
  - -2.873
  - 2.022
- start:
  - 4.658
  - 4.351
  goal:
  - -3.493
  - 4.355
obstacles:
- type: box
  center:
  - 0.93
  - -1.415
  size:
  - 1.097
  - 1.112
  yaw: 1.841
- type: circle
  center:
  - -0.388
  - -0.792
  radius: 0.318
- type: box
  center:
  - 1.955
  - 1.203
  size:
  - 0.903
  - 1.388
  yaw: 0.616
- type: box
  center:
  - 1.529
  - -1.726
  size:
  - 0.432
  - 1.221
  yaw: -1.108
- type: box
  center:
  - 2.219
  - 0.408
  size:
  - 1.184
  - 1.181
  yaw: 0.89
- type: box
  center:
  - -2.984
  - -1.455
  size:
  - 0.793
  - 1.002
  yaw: -2.935
- type: box
  center:
  - 2.067
  - -2.13
  size:
  - 0.792
  - 0.718
  yaw: 0.202
- type: box
  center:
  - 2.205
  - -0.119
  size:
  - 1.589
  - 1.303
  yaw: -2.256
- type: box
  center:
  - 1.794
  - -2.972
  size:
  - 1.033
  - 0.77
  yaw: -1.637
- type: circle
  center:
  - -1.333
  - 1.903
  radius: 0.405
- type: box
  center:
  - -1.195
  - -0.241
  size:
  - 0.415
  - 0.489
  yaw: 1.836
- type: circle
  center:
  - -1.944
  - 0.349
  radius: 0.498
- type: box
  center:
  - 0.745
  - -0.404
  size:
  - 0.455
  - 0.793
  yaw: 1.665
