# Two flats along one hallway: in each, a living room and kitchen across the hallway from three
# bedrooms and a bath. The second flat is an unmapped wing; its living room and a bedroom are exact
# twins of the first flat's (A.O.), and two bedrooms of the first flat are furnished alike (A+P).
name: apartment
layout: apartment
size: [36, 11]
seed: 5
rooms: 6
palette: warm
furniture_density: 0.8
camera: {width: 320, height: 240, fov_deg: 75, height_m: 1.3}
lighting: [day, dusk, night]
unmapped: [flat1-*]
twins:
  - {source: bedroom-0, target: bedroom-2, fidelity: 1.0}
  - {source: bedroom-1, target: flat1-bedroom-1, fidelity: 1.0}
  - {source: living, target: flat1-living, fidelity: 1.0}
  - {source: kitchen, target: flat1-kitchen, fidelity: 0.5}
