"""`topobench vpr …`: the place-recognition models."""

HELP = "VPR models: list, whiten, export, agreement"
