# Oxford RobotCar: one overcast traversal as the map, revisited at night, in snow and in sun.
# Our choice of traversals (the reference material does not list the paper's). Outdoor: d = 25 m.
name: real-robotcar
source: robotcar
setting: outdoor
t2: 0.5
d: 25.0
stride_m: 2.0
pairs:
  - {map: 2014-12-09-13-21-02, tests: [2014-12-16-18-44-24, 2015-02-03-08-45-10, 2015-05-19-14-06-38]}
