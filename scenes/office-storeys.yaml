# Two storeys of an office floor plate built to one plan: a corridor with eight offices off it,
# the core (a lift lobby, a lift and a stair behind a fire door) in place of the fourth office.
# The upper floor is the unmapped wing: a whole floor built and finished like the mapped one (one
# unit in ten differs: another chair, another picture, an accent wall). The test tour rides the lift
# to it — the robot took the lift to the wrong floor — so its windows look mapped (A.O.), and back
# on the mapped floor it revisits (a twin suite there makes some revisits ambiguous, A+P).
name: office-storeys
layout: corridor
size: [32, 12]
seed: 41
rooms: 8
palette: neutral
furniture_density: 0.7
camera: {width: 320, height: 240, fov_deg: 75, height_m: 1.3}
lighting: [day, dusk, night]
storeys: 2
storey_height_m: 3.9   # an office floor to floor (CTBUH: 3.9 m)
core: room-3
storey_fidelity: 0.9
unmapped: ["s1/*"]
twins:
  - {source: [corridor-0, room-0, room-1], target: [corridor-2, room-4, room-5], fidelity: 1.0}
