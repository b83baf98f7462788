# A corridor with eight equal offices off it. The east end (the last corridor segment and its two
# offices) is an unmapped wing: mapping traversals never enter it, so test sequences there are novel.
# Twins inside the mapped part make revisits ambiguous (A+P); twins in the wing make novel places
# look mapped (A.O.).
name: corridor-rooms
layout: corridor
size: [32, 12]
seed: 11
rooms: 8
palette: mixed
furniture_density: 0.7
camera: {width: 320, height: 240, fov_deg: 75, height_m: 1.3}
lighting: [day, dusk, night]
unmapped: [corridor-3, room-6, room-7]
twins:
  - {source: room-0, target: room-6, fidelity: 1.0}
  - {source: room-1, target: room-5, fidelity: 1.0}
  - {source: room-2, target: room-4, fidelity: 0.5}
  - {source: room-3, target: room-7, fidelity: 1.0}
