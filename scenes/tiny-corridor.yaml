# A tiny corridor world (24 × 8 m, 96 × 72 images) with an unmapped east end: generates in a minute.
name: tiny-corridor
layout: corridor
size: [24, 8]
seed: 4
rooms: 6
furniture_density: 0.8
camera: {width: 96, height: 72, fov_deg: 75, height_m: 1.3, lens: {kind: pinhole}, effects: off}
style: procedural   # boxes and procedural textures: no asset libraries needed, fast
unmapped: [corridor-2, room-4, room-5]
twins:
  - {source: room-0, target: room-4, fidelity: 1.0}
  - {source: room-1, target: room-5, fidelity: 1.0}
  - {source: room-0, target: room-3, fidelity: 1.0}
