# The full synthetic benchmark: 629 cases in the proportions of the paper's Table II
# (51 A+P, 384 P.O., 194 A.O.) from 28 worlds a round (four scenes, seven world seeds each; the
# shipped run takes three rounds), both variants, three test conditions cycled over the worlds.
#   topobench generate topobench-sim --out SPLIT --jobs 2
# Measured run time and the manifest to verify against: docs/results.md.
name: topobench-sim
seed: 2026
scenes: [scenes/corridor-rooms.yaml, scenes/office-cubicles.yaml, scenes/apartment.yaml, scenes/corridor-long.yaml]
worlds: 7
model: dinov2s-b6-vlad
whitening_dim: 64
cases: {A+P: 51, P.O.: 384, A.O.: 194}
L: 10
d: 3.0
spacing: 0.5
stride: 2
map_condition: {lighting: day}
test_conditions:
  - {lighting: dusk}
  - {lighting: night, moved: 0.2, clutter: 4}
  - {lighting: day, intensity: 0.6, moved: 0.3, clutter: 6, people: 3}
variants: [loop, kidnapped]
val_share: 0.2
max_rounds: 4
