"""TOPO-Bench-Sim: a benchmark for SLAM-free topological mapping under perceptual aliasing."""

__version__ = "0.1.0"
