"""Rerun recordings of cases and failures, with a blueprint that lays the views out."""
