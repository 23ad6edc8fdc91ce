"""Two chutectl recordings hold the same profile frames and trace samples,
bit for bit (their sequence numbers and server instances aside). Usage:
same_stream.py A.h5 B.h5; exits 1 naming what differs."""
import sys

import h5py

SKIP = {"sequence", "server_instance"}


def columns(path):
    with h5py.File(path, "r") as f:
        return {f"{group}/{name}": f[group][name][()] for group in ("profiles", "traces") for name in f[group]
                if name not in SKIP}


a, b = columns(sys.argv[1]), columns(sys.argv[2])
frames = len(a.get("profiles/step", []))
samples = len(a.get("traces/step", []))
differ = sorted(k for k in a.keys() | b.keys()
                if k not in a or k not in b or a[k].shape != b[k].shape or a[k].tobytes() != b[k].tobytes())
if frames == 0 or samples == 0:
    sys.exit(f"FAIL: {sys.argv[1]} holds {frames} profile frames and {samples} trace samples")
if differ:
    sys.exit(f"FAIL: the recordings differ in {', '.join(differ)}")
print(f"the same {frames} profile frames and {samples} trace samples, bit for bit")
