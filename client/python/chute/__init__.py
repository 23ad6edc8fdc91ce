"""Python side of the chute-flow DEM service: analysis of its results.

chute.stats: time averages with error bars (block averaging).
chute.flowline: stop brackets, onset tilts, eq. (7) fits and the Froude rule.
chute.steady: steady-flow averages of a recording and its flow state.
chute.profiles: the Bagnold fit, linearity, bulk constancy and the stress ratio of depth profiles.
chute.profile_average: profiles averaged bin by bin over a window, or in time blocks.
chute.fronts: the fronts of the start and the end of flow, a settled pile's breathing.
chute.recording: a recording as numpy arrays, its tilt replayed from its commands.
chute.client: chuted's commands and stream (needs chute.v1, the schema compiled by CMake).
"""
# chute.v1, the schema compiled to Python, is built into <build>/python/chute/v1
# (or installed beside this package): any `chute` folder on sys.path joins this one.
from pkgutil import extend_path

__path__ = extend_path(__path__, __name__)
