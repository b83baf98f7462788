"""The shipped model names a split is typed and mapped with by default (DESIGN §3: typing model ≠
mapper model). Kept apart from the registry so recipes and suites can name them without loading it."""

DEFAULT_MODEL = "effnet-lite0-gem"          # the reference (typing) model of generated and mined splits
DEFAULT_MAPPING_MODEL = "effnet-lite1-gem"  # the model the shipped suite's learned baselines run on (docs/vpr.md)
