"""Python side of the chute-flow DEM service: analysis of its results.

chute.stats: time averages with error bars (block averaging).
chute.flowline: stop brackets, onset tilts, eq. (7) fits and the Froude rule.
"""
