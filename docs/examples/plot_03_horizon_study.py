"""
A horizon-N study
=================

How much does a longer prediction horizon buy? ``rhc.studies.runner.run_study`` sails the open loop and the
RHC at each horizon on the same realisations (same waves, hand-over and sensor noise), on a Dask engine if
asked (``engine=``). ``rrs horizon-study`` is the same on the command line.
"""

import os

import matplotlib.pyplot as plt

from rhc.studies.experiment import ExperimentConfig
from rhc.studies.runner import run_study

QUICK = os.environ.get("RRS_DOCS_QUICK") == "1"
horizons = (1, 5, 10) if QUICK else (1, 2, 5, 10, 20)
base = ExperimentConfig(duration=60.0 if QUICK else 300.0)
study = run_study(("A",), ("open", "rhc"), horizons, realisations=1 if QUICK else 5, base=base, workers=1)
red = [study["summary"][("A", "rhc", "load", N)]["roll_rms_reduction_pct"] for N in horizons]
for N, r in zip(horizons, red, strict=True):
    print(f"N = {N:2d}: roll RMS reduction {r:5.1f} %")

fig, ax = plt.subplots(figsize=(6, 4))
ax.plot(horizons, red, marker="o")
ax.set_xscale("log")
ax.set_xticks(horizons, [str(N) for N in horizons])
ax.set_xlabel("horizon N [samples of 0.25 s]")
ax.set_ylabel("roll RMS reduction [%]")
ax.grid(alpha=0.3)
fig.tight_layout()
