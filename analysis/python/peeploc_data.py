"""PeepLoc HDF5 files as pandas DataFrames, for notebooks and the plotting scripts.

    import sys; sys.path.insert(0, "analysis/python")
    import peeploc_data as pd_

    crowd = pd_.dataset_table("data.h5", "crowd")            # one row per crowd reading
    est = pd_.results_estimators("results.h5")               # one row per estimator label
    aps = pd_.results_table("results.h5", "peeploc", "aps")  # the AP map with error_m, samples
    err = pd_.results_errors(["a.h5", "b.h5"])               # long: file, estimator, block, error_m
    runs = pd_.sweep_runs("sweep.h5")                        # /runs of a sweep, key paths as columns
    perr = pd_.sweep_errors("sweep.h5")                      # per-point errors (sweep --keep-errors)

Layouts: docs/hdf5-schema.md (datasets), docs/results-schema.md (results.h5),
docs/sweeps.md (sweep.h5). Strings come back as Python str; integer columns keep
their HDF5 integer type; NaN marks undefined metres as in the files. A worked
example: docs/notebooks.md. Needs Debian's python3-pandas, python3-h5py and
python3-numpy (scripts/setup.sh); python3-scipy for `ci95`.
"""

import math
import os

import h5py
import numpy as np
import pandas as pd

import peeploc_h5

SWEEP_SCHEMA = "peeploc-sweep/1"
RESULTS_SCHEMA = "peeploc-results-h5"
# analysis/stats.h: the ten statistics of a block, in table order.
STAT_NAMES = ["count", "discarded", "mean_m", "median_m", "std_m", "p75_m", "p90_m",
              "p95_m", "rmse_m", "max_m"]
BLOCKS = [("client", "fixes", "point"), ("ap", "aps", "ap")]


def _attr(obj, name, default=None):
    if obj is None or name not in obj.attrs:
        return default
    value = obj.attrs[name]
    return value.decode("utf-8") if isinstance(value, bytes) else value


def _group_frame(group):
    """Every 1-D dataset of an h5py group as a DataFrame column (strings as str)."""
    cols = {}
    for name, ds in group.items():
        if isinstance(ds, h5py.Dataset) and ds.ndim == 1:
            if h5py.check_string_dtype(ds.dtype) is not None:
                cols[name] = np.array(ds.asstr()[()], dtype=object)
            else:
                cols[name] = ds[()]
    lengths = {n: len(c) for n, c in cols.items()}
    if len(set(lengths.values())) > 1:
        raise ValueError(f"{group.file.filename}:{group.name}: columns have different lengths: "
                         f"{lengths}")
    return pd.DataFrame(cols)


# ---- datasets ------------------------------------------------------------------

def dataset_table(path, group):
    """A table of a dataset or results file (e.g. "crowd", "truth/aps") as a DataFrame;
    the columns' units are in df.attrs["units"]."""
    df = pd.DataFrame(peeploc_h5.read_table(path, group))
    df.attrs["units"] = peeploc_h5.read_units(path, group)
    return df


# ---- results.h5 ----------------------------------------------------------------

def _open_checked(path, group, schema, what):
    """The file open for reading when `group` has attribute schema == `schema`; else a
    ValueError naming the file and the command that writes one."""
    f = h5py.File(path, "r")
    if _attr(f.get(group), "schema") != schema:
        f.close()
        raise ValueError(f"{path}: not a {what}")
    return f


def _results_file(path):
    return _open_checked(path, "estimators", RESULTS_SCHEMA,
                         f"results file (no /estimators with schema {RESULTS_SCHEMA!r}; "
                         f"`peeploc run SCENARIO -o results.h5` writes one)")


def results_labels(path):
    """Estimator labels of a results file, in the file's order."""
    with _results_file(path) as f:
        return _labels(f)


def _labels(f):
    present = [k for k in f["estimators"].keys() if isinstance(f["estimators"][k], h5py.Group)]
    order = _attr(f["estimators"], "order", "") or ""
    labels = [n for n in order.split(",") if n in present]
    return labels + sorted(n for n in present if n not in labels)


def _is_oracle(f, label):
    """An oracle is given the true map: its aps group says estimated = 0 (results-schema.md);
    older files without the attribute: the registry's oracle_ prefix."""
    aps = f.get(f"estimators/{label}/aps")
    estimated = _attr(aps, "estimated")
    if estimated is not None:
        return int(estimated) == 0
    return label.startswith("oracle")


def results_meta(path):
    """File-level facts: scenario, seed, has_truth, scenario_text (the resolved scenario)."""
    with _results_file(path) as f:
        est = f["estimators"]
        meta = f.get("meta")
        return {"file": path, "scenario": _attr(est, "scenario", _attr(meta, "scenario_name", "?")),
                "seed": int(_attr(est, "seed", _attr(meta, "seed", 0))),
                "has_truth": bool(int(_attr(est, "has_truth", 1 if "truth" in f else 0))),
                "discarded_lt3_aps": int(_attr(est, "test_points_discarded_lt3_aps", 0)),
                "scenario_text": _attr(meta, "scenario_text", "") or ""}


def results_estimators(path):
    """One row per estimator label: file, scenario, seed, label, has_ap_map, oracle and the
    stored statistics of each block (`client_median_m`, `ap_unresolved`, ...)."""
    meta = results_meta(path)
    rows = []
    with _results_file(path) as f:
        for label in _labels(f):
            g = f["estimators"][label]
            row = {"file": path, "scenario": meta["scenario"], "seed": meta["seed"],
                   "estimator": label, "has_ap_map": bool(int(_attr(g, "has_ap_map", 0))),
                   "oracle": _is_oracle(f, label), "note": _attr(g, "note", "")}
            for block, _, _ in BLOCKS:
                s = g.get(f"stats/{block}")
                for name in STAT_NAMES:
                    key = "unresolved" if (block == "ap" and name == "discarded") else name
                    row[f"{block}_{key}"] = _attr(s, key, math.nan)
            rows.append(row)
    return pd.DataFrame(rows)


def results_table(path, label, table):
    """/estimators/<label>/<table> ("aps", "fixes", "device_offsets") as a DataFrame."""
    with _results_file(path) as f:
        g = f.get(f"estimators/{label}/{table}")
        if g is None:
            raise KeyError(f"{path}: no /estimators/{label}/{table} (labels: "
                           f"{', '.join(_labels(f))})")
        return _group_frame(g)


def results_errors(paths):
    """Per-point errors of one or more results files, long format: file, scenario, seed,
    estimator, oracle, block ("client" or "ap"), index (test point or AP), status, error_m
    (NaN for an unresolved AP or a failed fix) and, for APs, samples."""
    if isinstance(paths, (str, os.PathLike)):
        paths = [paths]
    frames = []
    for path in paths:
        meta = results_meta(path)
        with _results_file(path) as f:
            for label in _labels(f):
                g = f["estimators"][label]
                maps = bool(int(_attr(g, "has_ap_map", 0)))
                for block, table, index in BLOCKS:
                    if block == "ap" and not maps:
                        continue
                    t = g.get(table)
                    if t is None or "error_m" not in t:
                        continue
                    df = _group_frame(t)
                    out = pd.DataFrame({"index": df[index].astype(np.int64),
                                        "status": df["status"].astype(np.int64),
                                        "error_m": df["error_m"].astype(float)})
                    if not meta["has_truth"]:
                        out["error_m"] = math.nan
                    if "samples" in df:
                        out["samples"] = df["samples"].astype(np.int64)
                    out.insert(0, "block", block)
                    out.insert(0, "oracle", _is_oracle(f, label))
                    out.insert(0, "estimator", label)
                    out.insert(0, "seed", meta["seed"])
                    out.insert(0, "scenario", meta["scenario"])
                    out.insert(0, "file", path)
                    frames.append(out)
    if not frames:
        return pd.DataFrame(columns=["file", "scenario", "seed", "estimator", "oracle", "block",
                                     "index", "status", "error_m"])
    out = pd.concat(frames, ignore_index=True)
    if "samples" in out:
        out["samples"] = out["samples"].astype("Int64")  # <NA> on client rows
    return out


# ---- sweep.h5 ------------------------------------------------------------------

def _sweep_file(path):
    return _open_checked(path, "/", SWEEP_SCHEMA,
                         f"{SWEEP_SCHEMA} file (`peeploc sweep SPEC -o sweep.h5` writes one)")


def sweep_params(path):
    """The swept key paths in spec order and whether each is numeric: [(key, bool)]."""
    with _sweep_file(path) as f:
        names = [str(v) for v in f["params/name"].asstr()[()]]
        numeric = f["params/numeric"][()].astype(bool)
        return list(zip(names, (bool(n) for n in numeric)))


def sweep_points(path):
    """/points: point, scenario (resolved YAML) and each key path's value as written."""
    with _sweep_file(path) as f:
        return _group_frame(f["points"])


def sweep_runs(path):
    """/runs: one row per run and estimator, key paths as columns (float64 when numeric) and
    `<block>_<stat>` columns. df.attrs: name, replicates, params, numeric, estimators."""
    with _sweep_file(path) as f:
        df = _group_frame(f["runs"])
        params = [str(v) for v in f["params/name"].asstr()[()]]
        numeric = dict(zip(params, (bool(n) for n in f["params/numeric"][()])))
        df.attrs.update({"name": _attr(f, "name", ""), "replicates": int(_attr(f, "replicates", 1)),
                         "params": params, "numeric": numeric,
                         "estimators": (_attr(f, "estimators", "") or "").split(","),
                         "has_errors": "errors" in f})
    # Keep the key paths first and in spec order, the statistics after.
    front = ["run", "point", "replicate", "seed", "estimator"] + params
    return df[[c for c in front if c in df] + [c for c in df if c not in front]]


def sweep_estimator_params(path):
    """Every point's estimators as they ran (/point_estimators joined with /point_params,
    docs/sweeps.md): point, label, estimator, param, value (every declared parameter, defaults
    filled in; values as text). Empty for a file written before sweep.h5 recorded them.
    `df.pivot(index=["point", "label"], columns="param", values="value")` gives one row per
    point and label."""
    columns = ["point", "label", "estimator", "param", "value"]
    with _sweep_file(path) as f:
        if "point_estimators" not in f:
            return pd.DataFrame(columns=columns)
        estimators = _group_frame(f["point_estimators"])
        params = _group_frame(f["point_params"])
    out = params.merge(estimators, on=["point", "label"], how="left", validate="many_to_one")
    return out[columns]


def sweep_errors(path):
    """Per-point errors kept by `peeploc sweep --keep-errors` (/errors, docs/sweeps.md), joined
    with their run's key paths: run, point, replicate, estimator, <key paths>, block, error_m
    (one row per fixed test point / resolved AP: the errors the run's statistics came from)."""
    with _sweep_file(path) as f:
        if "errors" not in f:
            raise ValueError(f"{path}: no /errors group: the sweep was run without "
                             f"--keep-errors (rerun `peeploc sweep SPEC --keep-errors`)")
        errors = _group_frame(f["errors"])
    runs = sweep_runs(path)
    keys = ["run", "estimator"]
    info = runs[keys + ["point", "replicate"] + runs.attrs["params"]]
    out = errors.merge(info, on=keys, how="left", validate="many_to_one")
    front = ["run", "point", "replicate", "estimator"] + runs.attrs["params"]
    out = out[front + [c for c in out if c not in front]]
    out.attrs.update(runs.attrs)
    return out


# ---- statistics ----------------------------------------------------------------

def ci95(values):
    """Mean and the Student-t 95% confidence interval of the mean: (mean, lo, hi, n).
    lo = hi = NaN for fewer than 2 finite values (no spread to estimate)."""
    from scipy import stats as sstats
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return math.nan, math.nan, math.nan, 0
    mean = float(v.mean())
    if v.size < 2:
        return mean, math.nan, math.nan, 1
    half = float(sstats.t.ppf(0.975, v.size - 1)) * float(v.std(ddof=1)) / math.sqrt(v.size)
    return mean, mean - half, mean + half, int(v.size)


def error_stats(errors):
    """The metre statistics of analysis/stats.h over finite errors: numpy's 'linear'
    percentiles, std with ddof=1, rmse = sqrt(mean(e^2))."""
    e = np.sort(np.asarray(errors, dtype=float))
    e = e[np.isfinite(e)]
    s = {}
    if e.size == 0:
        return {n: math.nan for n in STAT_NAMES[2:]}
    s["mean_m"] = float(np.mean(e))
    s["median_m"] = float(np.percentile(e, 50))
    s["std_m"] = float(np.std(e, ddof=1)) if e.size > 1 else math.nan
    s["p75_m"] = float(np.percentile(e, 75))
    s["p90_m"] = float(np.percentile(e, 90))
    s["p95_m"] = float(np.percentile(e, 95))
    s["rmse_m"] = float(np.sqrt(np.mean(e * e)))
    s["max_m"] = float(e[-1])
    return s
