"""Synthetic splits at a target ambiguity: render, measure with the reference model, keep or adjust."""
