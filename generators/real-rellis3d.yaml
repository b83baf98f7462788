# RELLIS-3D (off-road): sequence 00000 as the map, the others as tests. Our choice. d = 10 m.
name: real-rellis3d
source: rellis3d
setting: outdoor
t2: 0.5
d: 10.0
stride_m: 1.0
pairs:
  - {map: "00000", tests: ["00001", "00002", "00003", "00004"]}
