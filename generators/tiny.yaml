# A tiny split (8 cases of one tiny world) to try generation in a minute: topobench generate tiny --out SPLIT
name: tiny
seed: 3
scenes: [scenes/tiny-corridor.yaml]
cases: {A+P: 2, P.O.: 4, A.O.: 2}
max_rounds: 4
whitening_dim: 16
test_conditions: [{lighting: dusk}]
# Its frames are 96×72: the typing model at an input near that size (docs/vpr.md) costs a third.
model: dinov2s-b6-vlad-small
