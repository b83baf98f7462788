# An open-plan office: rows of cubicles that all look alike, some copied outright. The three west
# columns are an unmapped wing (mapping traversals stay east of them), with exact twins of mapped
# cubicles in it; two more twins sit inside the mapped part.
name: office-cubicles
layout: office
size: [26, 16]
seed: 23
palette: neutral
furniture_density: 0.8
camera: {width: 320, height: 240, fov_deg: 75, height_m: 1.3}
lighting: [day, dusk, night]
unmapped: [cubicle-*-0, cubicle-*-1, cubicle-*-2]
twins:
  - {source: cubicle-0-3, target: cubicle-3-6, fidelity: 1.0}
  - {source: cubicle-1-4, target: cubicle-2-5, fidelity: 0.75}
  - {source: cubicle-0-5, target: cubicle-0-1, fidelity: 1.0}
  - {source: cubicle-3-4, target: cubicle-3-0, fidelity: 1.0}
  - {source: cubicle-1-6, target: cubicle-1-2, fidelity: 0.5}
