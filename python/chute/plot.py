"""Pictures of a recording: the latest and the time-averaged depth profiles
(phi, v_x, T and the stress ratio against tan theta) and the energy trace.

    /usr/bin/python3 -m chute.plot FILE.h5 [-o DIR] [--average-from TAU]

writes DIR/<stem>-profiles.png and DIR/<stem>-energy.png (DIR: beside the
file) and prints their paths, one per line. The average runs over the frames
from --average-from (default: the last third of the recording) to the end.
"""
import argparse
import pathlib
import sys

# The one module that joins the two rooms: it opens the file with the client
# side's reader and draws with the analysis.
from chute.analysis.recording_figures import energy_figure, profiles_figure
from chute.recording import open_recording


def plot(recording, out_dir=None, average_from=None):
    """Writes the two figures of `recording` and returns their paths."""
    rec = open_recording(recording)
    out = pathlib.Path(out_dir) if out_dir else pathlib.Path(recording).resolve().parent
    out.mkdir(parents=True, exist_ok=True)
    stem = pathlib.Path(recording).stem
    end = rec.end_time()
    paths = [out / f"{stem}-profiles.png", out / f"{stem}-energy.png"]
    profiles_figure(rec, end * 2.0 / 3.0 if average_from is None else average_from, paths[0])
    energy_figure(rec, paths[1])
    return paths


def main(argv=None):
    ap = argparse.ArgumentParser(prog="chute.plot", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("recording", help="a recording (chutectl record, a protocol's record, a campaign point)")
    ap.add_argument("-o", "--output", help="folder for the PNGs (default: the recording's)")
    ap.add_argument("--average-from", type=float, help="start of the averaged frames [tau] (default: last third)")
    args = ap.parse_args(argv)
    try:
        for p in plot(args.recording, args.output, args.average_from):
            print(p)
    except (OSError, ValueError, KeyError) as e:
        print(f"chute.plot: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
