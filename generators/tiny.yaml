# A tiny split (8 cases of one tiny world) to try generation in a minute: topobench generate tiny --out SPLIT
name: tiny
seed: 3
scenes: [scenes/tiny-corridor.yaml]
cases: {A+P: 2, P.O.: 4, A.O.: 2}
max_rounds: 4
whitening_dim: 16
test_conditions: [{lighting: dusk}]
