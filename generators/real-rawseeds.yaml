# Rawseeds Bicocca (indoor): one session as the map, the other sessions as tests. Our choice.
name: real-rawseeds
source: rawseeds
setting: indoor
t2: 0.5
stride_m: 0.3
pairs:
  - {map: Bicocca_2009-02-25b, tests: [Bicocca_2009-02-26a, Bicocca_2009-02-27a]}
