"""One colour per estimator label, the same in every figure of a report and a sweep plot.

The registered estimators have fixed colours (so `peeploc` is blue in every report);
other labels (variants such as `peeploc_huber`, compositions such as `peeploc:naive`)
take the unused colours in sorted label order, so a set of labels always gets the same
colours whatever order the files list them in. Oracles (given the true AP map) are drawn
dashed. Only colour strings here: no matplotlib import.
"""

# matplotlib's tab10 then tab20's light shades: distinguishable, print in grey as different
# lightnesses.
_TAB10 = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
          "#7f7f7f", "#bcbd22", "#17becf"]
_EXTRA = ["#aec7e8", "#ffbb78", "#98df8a", "#ff9896", "#c5b0d5", "#c49c94", "#f7b6d2",
          "#c7c7c7", "#dbdb8d", "#9edae5", "#393b79", "#637939", "#8c6d31", "#843c39"]
FIXED = {
    "peeploc": _TAB10[0],
    "naive": _TAB10[1],
    "oracle_slope": _TAB10[2],
    "oracle_naive": _TAB10[3],
    "fingerprint_knn": _TAB10[4],
    "fingerprint_rf": _TAB10[5],
    "fingerprint_xgb": _TAB10[6],
    "ftm_openlocate": _TAB10[7],
    "rss_ranging": _TAB10[8],
}
_FREE = [_TAB10[9]] + _EXTRA


def palette(labels):
    """{label: colour} for every label; deterministic in the set of labels."""
    out = {}
    free = iter(c for c in _FREE)
    for label in sorted(set(labels)):
        if label in FIXED:
            out[label] = FIXED[label]
    used = set(out.values())
    for label in sorted(set(labels)):
        if label in out:
            continue
        colour = next((c for c in free if c not in used), None)
        if colour is None:  # more labels than colours: reuse, the legend still names them
            colour = _FREE[len(out) % len(_FREE)]
        out[label] = colour
        used.add(colour)
    return out


def linestyle(oracle):
    """Oracles dashed, estimators solid."""
    return "--" if oracle else "-"
