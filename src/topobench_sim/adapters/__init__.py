"""Real datasets in their published layouts → our Traversal format (one module per format)."""
