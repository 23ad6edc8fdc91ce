"""Two chute checkpoint files hold the same state bit for bit: every
particle's values by id (the storage order may differ) and every contact
history. Usage: same_state.py A.h5 B.h5; exits 1 naming what differs."""
import sys

import h5py
import numpy as np


def by_id(f):
    order = np.argsort(f["particles/id"][()], kind="stable")
    return {k: f["particles"][k][()][order] for k in f["particles"]}


with h5py.File(sys.argv[1], "r") as a, h5py.File(sys.argv[2], "r") as b:
    pa, pb = by_id(a), by_id(b)
    differ = [k for k in pa.keys() | pb.keys() if k not in pa or k not in pb or pa[k].tobytes() != pb[k].tobytes()]
    differ += ["contacts/" + k for k in a["contacts"]
               if a["contacts"][k][()].tobytes() != b["contacts"][k][()].tobytes()]
    counts = (len(pa["id"]), len(a["contacts/id_first"]))
if differ:
    sys.exit(f"FAIL: the states differ in {', '.join(sorted(differ))}")
print(f"the same state: {counts[0]} particles, {counts[1]} contacts, bit for bit")
