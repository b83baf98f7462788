"""`topobench recipes …`: the shipped scenes, split generators and evaluation suites."""

HELP = "shipped recipes: list them, copy one to start your own"
