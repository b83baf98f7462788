# An apartment: living room and kitchen across a hallway from three bedrooms and a bath; two
# bedrooms furnished alike.
name: apartment
layout: apartment
size: [18, 11]
seed: 5
rooms: 6
palette: warm
furniture_density: 0.8
camera: {width: 320, height: 240, fov_deg: 75, height_m: 1.3}
lighting: [day, dusk, night]
twins:
  - {source: bedroom-0, target: bedroom-2, fidelity: 1.0}
