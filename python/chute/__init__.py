"""The Python side of the chute-flow DEM service, in two rooms that do not
import each other:

- the client side: chute.client (chuted's commands and stream; needs chute.v1,
  the schema compiled by CMake) and chute.recording (a recording as numpy
  arrays: what the service and chutectl write);
- chute.analysis: the science (the measures and the criteria they are judged
  by, block averages, the flow line, steady-flow averages, profiles, fronts,
  stationarity, figures). It reads data handed to it, never the service.

chute.plot, the command line of `chutectl plot`, is the one module that joins
them: it opens a recording and draws it. tests/check_boundaries.py checks
that neither room imports the other.
"""
# chute.v1, the schema compiled to Python, is built into <build>/python/chute/v1
# (or installed beside this package): any `chute` folder on sys.path joins this one.
from pkgutil import extend_path

__path__ = extend_path(__path__, __name__)
