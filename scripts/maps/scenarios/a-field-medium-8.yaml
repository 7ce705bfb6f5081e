name: a-field-medium-8
robot_radius: 0.3
robots:
- start:
  - -3.096
  - 2.926
  goal:
  - -4.706
  - -4.71
- start:
  - -4.08
  - 0.585
  goal:
  - 1.574
  - 1.4
- start:
  - 0.496
  - -2.69
  goal:
  - -0.221
  - -4.094
- start:
  - 3.349
  - -1.138
  goal:
  - 1.319
  - -4.626
- start:
  - -4.497
  - -2.523
  goal:
  - -0.047
  - -0.979
- start:
  - 2.925
  - -2.667
  goal:
  - -4.014
  - -1.151
- start:
  - -1.522
  - -4.694
  goal:
  - 3.658
  - -4.215
- start:
  - 2.525
  - 0.647
  goal:
  - -4.3
  - 3.19
obstacles:
- type: box
  center:
  - -2.424
  - -2.315
  size:
  - 1.19
  - 1.321
  yaw: -2.455
- type: circle
  center:
  - 2.083
  - 3.281
  radius: 0.419
- type: circle
  center:
  - -1.132
  - 1.508
  radius: 0.55
- type: circle
  center:
  - -0.716
  - 3.072
  radius: 0.665
- type: box
  center:
  - 1.683
  - -2.955
  size:
  - 1.023
  - 1.441
  yaw: -0.266
- type: circle
  center:
  - 2.917
  - 2.923
  radius: 0.367
- type: box
  center:
  - -1.938
  - -0.332
  size:
  - 0.616
  - 1.318
  yaw: -1.861
- type: circle
  center:
  - -2.922
  - -2.263
  radius: 0.526
