"""`topobench assets …`: the Sweet Home 3D model and texture libraries the worlds are made of."""

HELP = "asset libraries: install, list"
