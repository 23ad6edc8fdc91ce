"""Python side of the chute-flow DEM service: analysis of its results.

chute.stats: time averages with error bars (block averaging).
chute.flowline: stop brackets, onset tilts, eq. (7) fits and the Froude rule.
chute.steady: steady-flow averages of a recording and its flow state.
chute.profiles: the Bagnold fit, linearity, bulk constancy and the stress ratio of depth profiles.
chute.recording: a recording as numpy arrays, its tilt replayed from its commands.
"""
