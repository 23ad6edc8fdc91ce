"""Python side of the chute-flow DEM service: analysis of its results.

chute.stats: time averages with error bars (block averaging).
"""
