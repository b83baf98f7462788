"""`topobench vpr …`: the place-recognition models."""

HELP = "VPR models: list, vocabulary, whiten, export, agreement"
