# The demo split: three shipped scenes, 60+ cases of all three types in both variants,
# generated on 2 cores in a few minutes (`topobench generate demo --out SPLIT --jobs 2`).
name: demo
seed: 7
scenes: [scenes/corridor-rooms.yaml, scenes/office-cubicles.yaml, scenes/apartment.yaml]
model: dinov2s-b6-vlad
whitening_dim: 64
cases: {A+P: 12, P.O.: 30, A.O.: 18}
L: 10
d: 3.0
spacing: 0.5
stride: 2
map_condition: {lighting: day}
test_conditions:
  - {lighting: dusk}
  - {lighting: night, moved: 0.2, clutter: 4, people: 2}
variants: [loop, kidnapped]
val_share: 0.2
max_rounds: 4
