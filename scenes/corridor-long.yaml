# A long corridor with twelve offices, half of them on each side: three exact twins, one
# three-quarter twin and one half twin. Longer repeated stretches than corridor-rooms. The east
# third (two corridor segments, four offices) is an unmapped wing holding four of the twins.
# Seen through an equidistant fisheye, as the camera of the real corridor pair (tests/data/corridor) is.
name: corridor-long
layout: corridor
size: [44, 12]
seed: 31
rooms: 12
palette: neutral
furniture_density: 0.6
camera:
  width: 320
  height: 240
  height_m: 1.3
  lens: {kind: fisheye, fov_deg: 185, circle: 1.25}  # the circle wider than the frame, cut at top and bottom
  effects: {exposure_target: 0.28}  # metered brighter than mid-grey: white walls clip, as the real camera's do
lighting: [day, dusk, night]
unmapped: [corridor-4, corridor-5, room-8, room-9, room-10, room-11]
twins:
  - {source: room-0, target: room-9, fidelity: 1.0}
  - {source: room-2, target: room-7, fidelity: 1.0}
  - {source: room-3, target: room-10, fidelity: 1.0}
  - {source: room-1, target: room-8, fidelity: 0.75}
  - {source: room-4, target: room-11, fidelity: 0.5}
