"""Every threshold the analysis judges by, in one place.

A verdict of the analysis or of the reproduction's report (at rest, steady,
stopped, thick, lifted off, within the errors, trapped, ...) compares a
number with one of these; the documents that state a verdict state the
threshold from here too. The flow state's and the measures' windows are
the engine's as well (docs/measures.md; tests/data/measures.toml pins both
languages to them); the rest are the analysis' own.

Units d = m = g = 1, time in tau = sqrt(d/g).
"""

# -- The flow state (chute.analysis.measures.classify_flow; the engine's
# engine/chute/flow_state.hpp holds the same defaults).
REST_KINETIC_ENERGY = 1e-4     # [m g d] per particle: below it a pile is at rest
STEADY_FLUCTUATION = 0.10      # scatter about the fit / mean: below it, steady
TREND = 0.25                   # |fitted change over the window| / mean: beyond it, accelerating or decelerating
AVALANCHE_FLUCTUATION = 0.5    # scatter about the fit / mean: from it on, avalanching
STILL_SPEED = 1e-3             # [sqrt(g d)]: |the mean v_x averaged over STILL_WINDOW| below it: at rest ...
STILL_WINDOW = 20.0            # [tau] ... whatever the kinetic energy (an arrested pile that rings)

# -- The measures' windows (chute.analysis.measures).
BULK_RANGE = (0.25, 0.75)      # of the height: the bulk bins
SURFACE_DEPTH = 2.0            # [d]: the surface layer is [h - SURFACE_DEPTH, h]

# -- The flow state of the analysis before the shared definitions
# (summaries without a `definitions` field), as the reports describe it.
TREND_BEFORE = 0.25            # fitted change over the window / mean
INTERMITTENT_BEFORE = 0.5      # standard deviation about the mean / mean
BULK_RANGE_BEFORE = (0.2, 0.8)  # of the height

# -- Steady-flow averages (chute.analysis.steady): the window is the run's
# last (1 - STEADY_SKIP_FRACTION), far enough past the approach.
STEADY_SKIP_FRACTION = 1.0 / 3.0
MIN_WINDOW_SAMPLES = 32        # trace samples or frames a window's block averages need

# -- Stationarity (chute.analysis.stationarity): steady in the paper's sense.
RELAXATIONS = 3.0              # fitted relaxation times between the tilt change and the window
REMNANT_ERRORS = 1.0           # ... and the window starts where the approach's remnant is below this many errors of its mean
TREND_Z = 2.0                  # a slope this many standard errors from zero is a trend
MIN_BLOCKS = 8                 # block means the trend is fitted to, at least
MIN_EFFECTIVE_BLOCKS = 8.0     # independent block means (n_eff) a window needs to show it holds no trend: else undecided
MIN_WINDOW = 20.0              # [tau] left after the settled time, at least
NO_END_IN_SIGHT = 10.0         # a fitted relaxation time beyond this many run lengths saw no approach to an end
LONG_BLOCK = 250.0             # [tau] the long blocks that check a window mean's block error (stats.long_block_error)

# -- Stops and onsets (chute.analysis.flowline, the flow-line and onset campaigns).
MARGINAL_FACTOR = 3.0          # a stop verdict within this factor of the rest level is marginal (chute.analysis.stop_rule)
MIN_REST = 10.0                # [tau] a lowered pile stays below the rest level before its tilt counts as stopped
ONSET_LEVELS = (1e-3, 1e-2)    # [m g d]: theta_m is where the kinetic energy stays above a level ...
ONSET_SUSTAINED = 5.0          # [tau] ... for this long
ONSET_LEVEL = 1e-3             # the level whose theta_m the figures and the table use
EARLY_MOTION = 0.5             # [deg]: motion this close to a ramp's start is creep, not the onset
LIFT_OFF = 1.5                 # a lowered pile taller than this times its height at rest had lifted off
LOWERED_FLOWING = 1e-3         # [m g d]: a pile above this when lowered was moving in bulk

# -- Agreement.
AGREEMENT_SIGMAS = 2.0         # a deviation within this many standard errors agrees

# -- Depth profiles (the profile-family section).
THICK = 20.0                   # [d]: the paper's Bagnold piles, h >~ 20 d
THIN_RANGE = (5.0, 15.0)       # [d]: the paper's near-linear piles, 5 <~ h <~ 15 d
BAGNOLD_RANGE = (0.05, 0.9)    # of the height: the bins the Bagnold form is fitted to
RHEOLOGY_RANGE = (0.1, 0.9)    # of the height: the line's R^2 and the power laws
ROUTE_B_COLLAPSE_MARGIN = 1.0  # [deg]: the paper's Fig. 14 collapses route B for theta - theta_r >~ 1 deg
# A collapse: the scaled rates of those tilts spread by less than this
# (standard deviation over mean), while theta - theta_r itself varies
# several-fold across them; and a tilt closer to theta_r departs from their
# mean by more than twice that spread.
ROUTE_B_COLLAPSE_SPREAD = 0.2
QUIET = 1e-3                   # [m g d]: a 0.5-tau mean kinetic energy below 10 x the rest level is a lull

# -- Fronts on the long base (chute.analysis.fronts, the long-base section).
PLUG_WITHIN = 0.05             # a plug moves within this fraction of the surface velocity
PLUG_MELTED = 0.8              # of the height: once the plug's bottom is this high, the plug has melted
TRAPPED = 0.01                 # of the surface velocity at the change: a slower layer is trapped
FRONT_RISEN = 0.5              # of the height: a trapping front that reaches this high has risen through the pile
MOVING = 1e-2                  # [sqrt(g d)]: a pile whose mean v_x is above this flows
NO_SLIP = 0.2                  # base / surface velocity below this: the pile shears from the base, it does not slide
NEAR_STEADY = 0.05             # |relative change of the kinetic energy over the last 20 tau| below this: close to steady
