# OpenLORIS-Scene: for each scene, the first sequence is the map and the others revisit it
# under other lighting, clutter and viewpoints. Our choice of pairs (the reference material does not
# list the paper's). T2 = 0.5; set t2: 0.35 for the other variant.
# topobench generate generators/real-openloris.yaml --data ~/data/openloris --out out/openloris
name: real-openloris
source: openloris
setting: indoor
t2: 0.5
stride_m: 0.2
pairs:
  - {map: office1-1, tests: [office1-2, office1-3, office1-4, office1-5, office1-6, office1-7]}
  - {map: corridor1-1, tests: [corridor1-2, corridor1-3, corridor1-4, corridor1-5]}
  - {map: home1-1, tests: [home1-2, home1-3, home1-4, home1-5]}
  - {map: cafe1-1, tests: [cafe1-2]}
  - {map: market1-1, tests: [market1-2, market1-3]}
