# An open-plan office: rows of cubicles that all look alike, some copied outright.
name: office-cubicles
layout: office
size: [20, 16]
seed: 23
palette: neutral
furniture_density: 0.8
camera: {width: 320, height: 240, fov_deg: 75, height_m: 1.3}
lighting: [day, dusk, night]
twins:
  - {source: cubicle-0-0, target: cubicle-3-4, fidelity: 1.0}
  - {source: cubicle-1-1, target: cubicle-2-3, fidelity: 0.75}
  - {source: cubicle-0-2, target: cubicle-0-5, fidelity: 0.5}
