# A corridor with eight equal offices off it. Two offices are exact twins of others and one is a
# half-changed twin: the repeated structure that makes revisits ambiguous.
name: corridor-rooms
layout: corridor
size: [32, 12]
seed: 11
rooms: 8
palette: mixed
furniture_density: 0.7
camera: {width: 320, height: 240, fov_deg: 75, height_m: 1.3}
lighting: [day, dusk, night]
twins:
  - {source: room-0, target: room-6, fidelity: 1.0}
  - {source: room-1, target: room-5, fidelity: 1.0}
  - {source: room-2, target: room-4, fidelity: 0.5}
