"""The shipped model names a split is typed and mapped with by default (DESIGN §3: typing model ≠
mapper model). Kept apart from the registry so recipes and suites can name them without loading it."""

DEFAULT_MODEL = "dinov2s-b6-vlad"          # the reference (typing) model of generated and mined splits (docs/vpr.md)
DEFAULT_MAPPING_MODEL = "dinov2s-b7-vlad"  # the model the shipped suite's learned baselines run on (docs/vpr.md)
