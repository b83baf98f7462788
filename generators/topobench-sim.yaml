# The full synthetic benchmark: 629 cases in the proportions of the paper's Table II
# (51 A+P, 384 P.O., 194 A.O.) from 25 buildings (five scenes, five world seeds each), each mapped
# once and toured in up to three test sessions, one per test condition, as real datasets are (one
# mapping run, several query runs): round 0 builds the worlds; later rounds send another session
# through them, only as many as the quotas still open need (docs/generation.md, "Rounds").
# Test tours are driven as a second robot would (test_motion: off the map's line, at another
# speed, looking around; docs/generation.md says where each value comes from), and
# office-storeys' unmapped wing is a whole identical floor (the robot took the lift to the wrong one).
#   topobench generate topobench-sim --out SPLIT --jobs 2
# Measured run time and the manifest to verify against: docs/results.md.
name: topobench-sim
seed: 2026
scenes: [scenes/corridor-rooms.yaml, scenes/office-cubicles.yaml, scenes/apartment.yaml, scenes/corridor-long.yaml,
         scenes/office-storeys.yaml]
worlds: 5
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
test_motion: {}
