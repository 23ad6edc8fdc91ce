"""The analysis of the service's results, apart from the client: it imports
nothing of chute.client, chute.recording or the schema chute.v1 (a
recording reaches it as an object with the fields of chute.recording's
Recording).

chute.analysis.criteria: every threshold the analysis judges by, in one place.
chute.analysis.measures: the measures' one definition (docs/measures.md) and the flow state.
chute.analysis.stats: time averages with error bars (block averaging).
chute.analysis.flowline: stop brackets, onset tilts, eq. (7) fits and the Froude rule.
chute.analysis.steady: steady-flow averages of a recording and its flow state.
chute.analysis.stationarity: whether a series is steady over a window (a tested claim).
chute.analysis.profiles: the Bagnold fit, linearity, bulk constancy and the stress ratio of depth profiles.
chute.analysis.profile_average: profiles averaged bin by bin over a window, or in time blocks.
chute.analysis.fronts: the fronts of the start and the end of flow, a settled pile's breathing.
chute.analysis.recording_figures: the pictures `chutectl plot` draws of a recording.
"""
