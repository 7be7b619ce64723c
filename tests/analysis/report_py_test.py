#!/usr/bin/python3
"""Test of analysis/python/peeploc_report.py (run by ctest: analysis_python_report).

    /usr/bin/python3 tests/analysis/report_py_test.py <analysis/python dir> <work dir> [peeploc]

Builds small synthetic results.h5 files with h5py in the layout of
docs/results-schema.md and runs the report on them: five files pooled into PDF
and PNG figures with one colour per estimator label across every figure (seen
through a wrapper of the report's save()), coinciding AP curves both drawn and
named in the legend, no paper overlay on a scenario that is not the paper's and
one on scenarios/paper/A.yaml's text, pooled statistics and Student-t
intervals in summary.md/.csv equal to numpy's, and a LaTeX table that a small
booktabs parser (and pdflatex, when installed) accepts; a recorded-style file
without /truth, and bad options. With the path of a peeploc binary, `peeploc
report` passes several files, --format, --dpi and --paper-overlay through.
"""

import csv
import math
import os
import shutil
import subprocess
import sys

import h5py
import matplotlib
import matplotlib.colors
import matplotlib.lines
import numpy as np

FAILURES = []


def paper_numbers():
    """The paper's AP median and PeepLoc's Table 3 row, as 2-decimal text, read
    here from their one source (analysis/paper_numbers.csv) rather than retyped."""
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "analysis",
                        "paper_numbers.csv")
    with open(path, newline="") as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    ap = ["%.2f" % float(r["median_m"]) for r in rows if r["figure"] == "ap_median"][0]
    peeploc = [r for r in rows if r["figure"] == "table3" and r["estimator"] == "peeploc"][0]
    return ap, "| %.2f | %.2f | %.2f |" % tuple(float(peeploc[k]) for k in ("mean_m", "median_m", "std_m"))


PAPER_AP_MEDIAN, PAPER_PEEPLOC_CELLS = paper_numbers()


def check(cond, message):
    if not cond:
        FAILURES.append(message)
        print("FAIL: " + message)


def table(f, group, **cols):
    g = f.require_group(group)
    for name, values in cols.items():
        arr = np.asarray(values)
        if arr.dtype.kind in "US":
            g.create_dataset(name, data=[str(v) for v in values], dtype=h5py.string_dtype())
        else:
            g.create_dataset(name, data=arr)
    return g


def stats(errors, count, discarded, ap=False):
    e = np.sort(np.asarray(errors, dtype=float))
    return {"count": count, ("unresolved" if ap else "discarded"): discarded,
            "mean_m": e.mean(), "median_m": np.percentile(e, 50), "std_m": e.std(ddof=1),
            "p75_m": np.percentile(e, 75), "p90_m": np.percentile(e, 90),
            "p95_m": np.percentile(e, 95), "rmse_m": np.sqrt(np.mean(e * e)), "max_m": e[-1]}


def make_results(path, seed, with_truth, scenario="synthetic", scenario_text=""):
    rng = np.random.default_rng(seed)
    n_aps, n_points, n_walks = 5, 12, 3
    true_ap = np.column_stack([rng.uniform(2, 28, n_aps), rng.uniform(2, 18, n_aps)])
    true_pt = np.column_stack([rng.uniform(2, 28, n_points), rng.uniform(2, 18, n_points)])
    with h5py.File(path, "w") as f:
        meta = f.create_group("meta")
        meta.attrs["schema"] = "peeploc-dataset"
        meta.attrs["scenario_name"] = scenario
        meta.attrs["scenario_text"] = scenario_text
        meta.attrs["seed"] = np.uint64(seed)
        world = f.create_group("world")
        for k, v in (("bounds_min_x_m", 0.0), ("bounds_min_y_m", 0.0),
                     ("bounds_max_x_m", 30.0), ("bounds_max_y_m", 20.0)):
            world.attrs[k] = v
        table(f, "/world/walls", x0_m=[0, 30, 30, 0, 15, 0], y0_m=[0, 0, 20, 20, 0, 10],
              x1_m=[30, 30, 0, 0, 15, 12], y1_m=[0, 20, 20, 0, 8, 10])
        walk = np.repeat(np.arange(n_walks), 20).astype(np.int32)
        t = np.tile(np.linspace(0, 1, 20), n_walks)
        true_x = 1 + 26 * t
        true_y = 2 + 5 * walk + 3 * t
        table(f, "/trajectory", walk=walk, est_x_m=true_x + 1.5 * t, est_y_m=true_y - 1.0 * t)
        tp = f.require_group("test_points")
        tp.create_dataset("device", data=np.zeros(n_points, np.int32))
        tp.attrs["discarded"] = np.int64(3)
        if with_truth:
            table(f, "/truth/aps", x_m=true_ap[:, 0], y_m=true_ap[:, 1])
            table(f, "/truth/test_points", x_m=true_pt[:, 0], y_m=true_pt[:, 1])
            table(f, "/truth/trajectory", x_m=true_x, y_m=true_y)
        est = f.create_group("estimators")
        est.attrs["schema"] = "peeploc-results-h5"
        est.attrs["schema_version"] = np.int64(1)
        est.attrs["order"] = "peeploc,naive,oracle_slope,fingerprint_knn"
        est.attrs["scenario"] = scenario
        est.attrs["seed"] = np.uint64(seed)
        est.attrs["has_truth"] = np.int64(1 if with_truth else 0)
        est.attrs["test_points_discarded_lt3_aps"] = np.int64(3)
        errors = {}
        # naive gets peeploc's AP map (the same Eq. 6 fit, as in the simulator): its AP
        # curve coincides with peeploc's. oracle_slope is given the true map (estimated 0).
        shared_ap_est = true_ap + rng.normal(0, 1.0, true_ap.shape)
        for name, maps, client_sigma in (("peeploc", True, 2.0), ("naive", True, 3.5),
                                         ("oracle_slope", False, 1.0),
                                         ("fingerprint_knn", False, 6.0)):
            base = "/estimators/" + name
            g = f.create_group(base)
            g.attrs["has_ap_map"] = np.int64(1 if maps else 0)
            g.attrs["note"] = ""
            ap_status = np.zeros(n_aps, np.uint8)
            ap_status[-1] = 1  # one unresolved AP
            ap_est = true_ap.copy() if name == "oracle_slope" else shared_ap_est
            ap_err = np.hypot(*(ap_est - true_ap).T)
            ap_err[ap_status != 0] = np.nan
            table(f, base + "/aps", ap=np.arange(n_aps, dtype=np.int32), x_m=ap_est[:, 0],
                  y_m=ap_est[:, 1], status=ap_status,
                  status_name=["converged"] * (n_aps - 1) + ["too_few_samples"],
                  error_m=ap_err if with_truth else np.full(n_aps, np.nan))
            f[base + "/aps"].attrs["estimated"] = np.int64(0 if name.startswith("oracle") else 1)
            fix_status = np.zeros(n_points, np.uint8)
            fix_status[0] = 4  # one failed fix
            fix = true_pt + rng.normal(0, client_sigma / 1.4, true_pt.shape)
            fix_err = np.hypot(*(fix - true_pt).T)
            fix_err[fix_status != 0] = np.nan
            table(f, base + "/fixes", point=np.arange(n_points, dtype=np.int32), x_m=fix[:, 0],
                  y_m=fix[:, 1], aps_used=np.full(n_points, 3, np.int32), status=fix_status,
                  error_m=fix_err if with_truth else np.full(n_points, np.nan))
            ce = fix_err[np.isfinite(fix_err)]
            ae = ap_err[np.isfinite(ap_err)]
            blocks = [("client", ce, n_points - 1, 1, False)]
            if maps:
                blocks.append(("ap", ae, n_aps - 1, 1, True))
            for block, e, count, disc, is_ap in blocks:
                s = stats(e, count, disc, is_ap) if with_truth else \
                    {"count": count, ("unresolved" if is_ap else "discarded"): disc}
                sg = f.require_group("%s/stats/%s" % (base, block))
                for k, v in s.items():
                    sg.attrs[k] = np.int64(v) if k in ("count", "discarded", "unresolved") else float(v)
                e_sorted = np.sort(e) if with_truth else np.zeros(0)
                table(f, "%s/cdf/%s" % (base, block), error_m=e_sorted,
                      probability=np.arange(1, e_sorted.size + 1) / max(e_sorted.size, 1))
            errors[name] = (ce, ae)
    return errors



def parse_booktabs(text):
    """A small parser of the LaTeX table the report writes: one table environment holding
    one tabular, \\toprule before \\midrule before \\bottomrule, every row with as many
    unescaped & cells as the column spec has columns and ending in \\\\, balanced braces,
    no unescaped specials in cells. Returns the rows as lists of cell strings (header first);
    raises ValueError naming the line."""
    lines = [l for l in text.splitlines() if l.strip() and not l.lstrip().startswith("%")]
    depth = 0
    for n, line in enumerate(lines, 1):
        for i, c in enumerate(line):
            if c in "{}" and (i == 0 or line[i - 1] != "\\"):
                depth += 1 if c == "{" else -1
                if depth < 0:
                    raise ValueError("line %d: unbalanced }" % n)
    if depth != 0:
        raise ValueError("unbalanced braces")
    def index(cmd):
        hits = [i for i, l in enumerate(lines) if l.strip().startswith(cmd)]
        if len(hits) != 1:
            raise ValueError("%s appears %d times" % (cmd, len(hits)))
        return hits[0]
    begin_t, end_t = index("\\begin{table}"), index("\\end{table}")
    begin, end = index("\\begin{tabular}"), index("\\end{tabular}")
    top, bottom = index("\\toprule"), index("\\bottomrule")
    mids = [i for i, l in enumerate(lines) if l.strip() == "\\midrule"]
    if not (begin_t < begin < top < min(mids or [top]) and max(mids or [bottom]) < bottom < end < end_t):
        raise ValueError("environments or rules out of order")
    spec = lines[begin].strip()[len("\\begin{tabular}{"):-1]
    ncols = sum(1 for c in spec if c in "lrc")
    rows = []
    for n in range(top + 1, bottom):
        line = lines[n].strip()
        if line == "\\midrule":
            continue
        if not line.endswith("\\\\"):
            raise ValueError("line %r does not end in \\\\" % line)
        body = line[:-2]
        cells, cur, prev = [], "", ""
        for c in body:
            if c == "&" and prev != "\\":
                cells.append(cur.strip())
                cur = ""
            else:
                cur += c
            prev = c
        cells.append(cur.strip())
        if len(cells) != ncols:
            raise ValueError("row %r has %d cells, the spec %r has %d" % (line, len(cells), spec, ncols))
        for cell in cells:
            for i, c in enumerate(cell):
                if c in "_%#&" and (i == 0 or cell[i - 1] != "\\"):
                    raise ValueError("unescaped %r in cell %r" % (c, cell))
        rows.append(cells)
    return rows


class FigureSpy:
    """Wraps peeploc_report.save: records, per figure, the colour of every artist tagged
    with an estimator label (gid), the titles and the legend texts, then saves as usual."""

    def __init__(self, module):
        self.module = module
        self.original = module.save
        self.figures = {}
        module.save = self

    def __call__(self, fig, out_dir, stem, formats, dpi):
        colours, texts = {}, []
        for artist in fig.findobj():
            gid = artist.get_gid()
            if gid is None:
                continue
            if isinstance(artist, matplotlib.lines.Line2D):
                c = artist.get_color()
            else:
                c = artist.get_facecolor()[0]
            colours.setdefault(gid, set()).add(matplotlib.colors.to_hex(c))
        for ax in fig.axes:
            texts.append(ax.get_title())
            legend = ax.get_legend()
            if legend is not None:
                texts += [t.get_text() for t in legend.get_texts()]
        if fig._suptitle is not None:
            texts.append(fig._suptitle.get_text())
        self.figures[stem] = {"colours": colours, "texts": texts}
        return self.original(fig, out_dir, stem, formats, dpi)


def run_in_process(python_dir, argv):
    """Runs the report's main() here (so the spy sees the figures); returns (code, spy)."""
    sys.path.insert(0, python_dir)
    import peeploc_report
    spy = FigureSpy(peeploc_report)
    try:
        code = peeploc_report.main(argv)
    finally:
        peeploc_report.save = spy.original
    return code, spy


def main():
    python_dir, work = sys.argv[1], sys.argv[2]
    peeploc = sys.argv[3] if len(sys.argv) > 3 else None
    os.makedirs(work, exist_ok=True)
    script = os.path.join(python_dir, "peeploc_report.py")

    # Five results files of a scenario that is not the paper's: pooled, PDF and PNG.
    paths, errs = [], []
    for seed in range(1, 6):
        p = os.path.join(work, "r%d.h5" % seed)
        errs.append(make_results(p, seed, True))
        paths.append(p)
    out = os.path.join(work, "report5")
    code, spy = run_in_process(python_dir, paths + ["-o", out, "--format", "pdf", "--format", "png",
                                                   "--dpi", "60"])
    check(code == 0, "report on 5 files exit %d" % code)
    stems = ["ap_error_cdf", "client_error_cdf", "slope_ablation_cdf", "client_error_intervals"] + \
        ["floorplan_synthetic_seed%d" % s for s in range(1, 6)]
    for stem in stems:
        for ext, magic in (("pdf", b"%PDF-"), ("png", b"\x89PNG")):
            p = os.path.join(out, "%s.%s" % (stem, ext))
            ok = os.path.isfile(p) and open(p, "rb").read(5).startswith(magic)
            check(ok, "missing or not a %s: %s" % (ext, p))
        check(not os.path.exists(os.path.join(out, stem + ".svg")), "svg written without --format svg")
    # One colour per label across every figure, and distinct labels distinct colours.
    seen = {}
    for stem, fig in spy.figures.items():
        for label, colours in fig["colours"].items():
            seen.setdefault(label, set()).update(colours)
    check(set(seen) >= {"peeploc", "naive", "oracle_slope", "fingerprint_knn"},
          "labels tagged in the figures: %s" % sorted(seen))
    for label, colours in seen.items():
        check(len(colours) == 1, "%s has %d colours across figures: %s" % (label, len(colours), colours))
    firsts = [next(iter(c)) for c in seen.values()]
    check(len(set(firsts)) == len(firsts), "two labels share a colour: %s" % seen)
    for stem in stems:
        check(stem in spy.figures and spy.figures[stem]["colours"],
              "%s: no artist tagged with an estimator label" % stem)
    # Coinciding AP curves: both drawn, the legend says so.
    ap_texts = spy.figures["ap_error_cdf"]["texts"]
    check(any(t.startswith("naive") and "coincides with peeploc" in t for t in ap_texts),
          "AP legend does not say naive coincides with peeploc: %s" % ap_texts)
    check(set(spy.figures["ap_error_cdf"]["colours"]) == {"peeploc", "naive"},
          "AP CDF curves: %s" % spy.figures["ap_error_cdf"]["colours"])
    # Not the paper's scenario: no paper numbers or figure numbers anywhere.
    all_texts = " ".join(t for f in spy.figures.values() for t in f["texts"])
    check("Fig." not in all_texts and PAPER_AP_MEDIAN not in all_texts and "paper" not in all_texts,
          "paper overlay on a scenario that is not the paper's: %s" % all_texts)
    check("pooled over 5 files: synthetic (seeds 1, 2, 3, 4, 5)" in all_texts,
          "titles do not say what is pooled: %s" % all_texts)
    summary = open(os.path.join(out, "summary.md"), encoding="utf-8").read()
    # The summary lists its input files by path: a checkout under a directory named "*paper*" must not fail this.
    summary_text = summary.replace(os.path.abspath(work), "").replace(work, "")
    check("paper" not in summary_text.replace("the paper)", "") and "(paper only)" not in summary_text,
          "paper numbers in the summary of a non-paper scenario")

    # Pooled statistics and intervals: summary.md, summary.csv, summary.tex against numpy.
    from scipy import stats as sstats
    for name in ("peeploc", "naive", "oracle_slope", "fingerprint_knn"):
        ce = np.concatenate([e[name][0] for e in errs])
        per_file_median = np.array([np.median(e[name][0]) for e in errs])
        per_file_mean = np.array([np.mean(e[name][0]) for e in errs])
        half = lambda v: sstats.t.ppf(0.975, v.size - 1) * v.std(ddof=1) / math.sqrt(v.size)
        client_part = summary.split("## Client error")[1].split("## AP error")[0]
        row = [l for l in client_part.splitlines() if l.startswith("| %s |" % name)]
        check(len(row) == 1, "no summary row for " + name)
        if not row:
            continue
        cells = [c.strip() for c in row[0].strip("|").split("|")]
        check(cells[1] == str(ce.size) and cells[2] == "5",
              "%s count/discarded %s/%s, expected %d/5" % (name, cells[1], cells[2], ce.size))
        for i, value in ((3, ce.mean()), (4, np.median(ce)), (5, ce.std(ddof=1)),
                         (8, np.percentile(ce, 95)), (10, ce.max())):
            check(cells[i] == "%.2f" % value, "%s column %d is %s, expected %.2f"
                  % (name, i, cells[i], value))
        m, h = per_file_mean.mean(), half(per_file_mean)
        check(cells[11] == "[%.2f, %.2f]" % (m - h, m + h), "%s mean CI %s, expected [%.2f, %.2f]"
              % (name, cells[11], m - h, m + h))
        m, h = per_file_median.mean(), half(per_file_median)
        check(cells[12] == "[%.2f, %.2f]" % (m - h, m + h), "%s median CI %s" % (name, cells[12]))
    with open(os.path.join(out, "summary.csv"), encoding="utf-8") as f:
        csv_rows = list(csv.DictReader(f))
    peeploc_csv = [r for r in csv_rows if r["estimator"] == "peeploc" and r["block"] == "client"]
    check(len(peeploc_csv) == 1, "summary.csv peeploc client row")
    if peeploc_csv:
        pm = np.array([np.median(e["peeploc"][0]) for e in errs])
        lo = pm.mean() - sstats.t.ppf(0.975, 4) * pm.std(ddof=1) / math.sqrt(5)
        check(abs(float(peeploc_csv[0]["median_m_ci95_lo"]) - lo) < 1e-9,
              "summary.csv median CI lo %s, expected %r" % (peeploc_csv[0]["median_m_ci95_lo"], lo))
        check(peeploc_csv[0]["oracle"] == "0" and
              [r["oracle"] for r in csv_rows if r["estimator"] == "oracle_slope"] == ["1"],
              "oracle column")
    tex = open(os.path.join(out, "summary.tex"), encoding="utf-8").read()
    try:
        tex_rows = parse_booktabs(tex)
    except ValueError as exc:
        tex_rows = []
        check(False, "summary.tex does not parse: %s\n%s" % (exc, tex))
    check(len(tex_rows) == 1 + 4 + 2, "summary.tex rows: %s" % tex_rows)
    knn = [r for r in tex_rows if r[0] == "fingerprint\\_knn"]
    check(len(knn) == 1, "escaped label fingerprint\\_knn missing from summary.tex")
    pe = [r for r in tex_rows if r[0] == "peeploc" and r[1] == "client"]
    if pe:
        ce = np.concatenate([e["peeploc"][0] for e in errs])
        check(pe[0][5].startswith("%.2f [" % np.median(ce)), "tex median cell %r" % pe[0][5])
    if shutil.which("pdflatex"):
        doc = os.path.join(work, "table_doc.tex")
        with open(doc, "w", encoding="utf-8") as f:
            f.write("\\documentclass{article}\\usepackage{booktabs}\\begin{document}\n"
                    "\\input{%s}\n\\end{document}\n" % os.path.join(out, "summary.tex"))
        proc = subprocess.run(["pdflatex", "-interaction=nonstopmode", "-halt-on-error",
                               "-output-directory", work, doc], capture_output=True, text=True)
        check(proc.returncode == 0, "pdflatex failed:\n" + proc.stdout[-2000:])

    # The paper's scenario (the kept scenario text is scenarios/paper/A.yaml): overlay on.
    paper_a = os.path.join(python_dir, "..", "..", "scenarios", "paper", "A.yaml")
    text = open(paper_a, encoding="utf-8").read()
    pa = os.path.join(work, "paperA.h5")
    make_results(pa, 7, True, scenario="A", scenario_text=text)
    code, spy = run_in_process(python_dir, [pa, "-o", os.path.join(work, "report_paper")])
    check(code == 0, "paper report exit %d" % code)
    ap_texts = " ".join(spy.figures.get("ap_error_cdf", {"texts": []})["texts"])
    check("paper median %s m" % PAPER_AP_MEDIAN in ap_texts and "(paper Fig. 9a)" in ap_texts,
          "paper overlay missing on the paper's scenario: %s" % ap_texts)
    # The same text changed in one value is no longer the paper's scenario.
    pb = os.path.join(work, "notpaperA.h5")
    make_results(pb, 7, True, scenario="A", scenario_text=text.replace("walks: 10", "walks: 11"))
    check("walks: 10" in text, "scenarios/paper/A.yaml no longer has walks: 10 (update the test)")
    code, spy = run_in_process(python_dir, [pb, "-o", os.path.join(work, "report_notpaper")])
    texts = " ".join(t for f in spy.figures.values() for t in f["texts"])
    check(code == 0 and "Fig." not in texts and PAPER_AP_MEDIAN not in texts,
          "overlay drawn on a modified paper scenario: %s" % texts)
    # --paper-overlay forces it, with the paper's Table 3 beside the labels.
    out3 = os.path.join(work, "report_forced")
    proc = subprocess.run([sys.executable, script, paths[0], paths[1], "-o", out3, "--paper-overlay"],
                          capture_output=True, text=True)
    check(proc.returncode == 0, "--paper-overlay exit %d: %s" % (proc.returncode, proc.stderr))
    summary = open(os.path.join(out3, "summary.md"), encoding="utf-8").read()
    peeploc_row = [l for l in summary.splitlines() if l.startswith("| peeploc |")]
    check(peeploc_row and peeploc_row[0].endswith(PAPER_PEEPLOC_CELLS),
          "paper Table 3 figures not beside peeploc")
    check("Core Location (iOS) (paper only)" in summary, "paper-only rows missing")
    check("paper: median %s m" % PAPER_AP_MEDIAN in summary, "AP paper median missing")
    check(os.path.isfile(os.path.join(out3, "ap_error_cdf.png")), "default format is not png")
    ap = np.concatenate([errs[0]["peeploc"][1], errs[1]["peeploc"][1]])
    ap_row = [l for l in summary.split("## AP error")[-1].splitlines() if l.startswith("| peeploc |")]
    check(ap_row and ("| %.2f |" % np.median(ap)) in ap_row[0], "AP median missing")
    check("fewer than 3 APs" in summary and ": 6" in summary, "discarded test points missing")

    # Bad options: exact messages, nothing written.
    for argv, message in (([paths[0], "-o", os.path.join(work, "bad"), "--format", "png,gif"],
                           "peeploc_report: --format gif: unknown; valid: png, pdf, svg"),
                          ([paths[0], "-o", os.path.join(work, "bad"), "--dpi", "0"],
                           "peeploc_report: --dpi 0: must be positive")):
        proc = subprocess.run([sys.executable, script] + argv, capture_output=True, text=True)
        check(proc.returncode == 2 and proc.stderr.strip() == message,
              "%s: exit %d, stderr %r" % (argv, proc.returncode, proc.stderr))
    check(not os.path.exists(os.path.join(work, "bad")), "bad options created the output directory")

    # Recorded data without truth: no error figures, still a floorplan and a summary.
    c = os.path.join(work, "c.h5")
    make_results(c, 3, False)
    out2 = os.path.join(work, "report_notruth")
    proc = subprocess.run([sys.executable, script, c, "-o", out2], capture_output=True, text=True)
    check(proc.returncode == 0, "no-truth report exit %d: %s" % (proc.returncode, proc.stderr))
    check(os.path.isfile(os.path.join(out2, "floorplan_synthetic_seed3.png")),
          "no-truth floorplan missing")
    check(not os.path.exists(os.path.join(out2, "client_error_cdf.png")),
          "client CDF drawn without truth")
    s2 = open(os.path.join(out2, "summary.md"), encoding="utf-8").read()
    check("no /truth group" in s2, "no-truth note missing")
    check("| peeploc | 11 | 1 | - |" in s2, "no-truth counts row missing:\n" + s2)

    # `peeploc report` passes several files and the options through (app/src/pipeline.cc).
    if peeploc:
        out4 = os.path.join(work, "report_cli")
        proc = subprocess.run([peeploc, "report", paths[0], paths[1], paths[2], "-o", out4,
                               "--format", "pdf,svg", "--dpi", "50", "--paper-overlay"],
                              capture_output=True, text=True)
        check(proc.returncode == 0, "peeploc report exit %d: %s" % (proc.returncode, proc.stderr))
        check(all(os.path.isfile(os.path.join(out4, "client_error_cdf." + e)) for e in ("pdf", "svg"))
              and not os.path.exists(os.path.join(out4, "client_error_cdf.png")),
              "peeploc report --format pdf,svg: %s" % (os.listdir(out4) if os.path.isdir(out4) else "-"))
        s4 = open(os.path.join(out4, "summary.md"), encoding="utf-8").read() \
            if os.path.isfile(os.path.join(out4, "summary.md")) else ""
        check("pooled over 3 files" in s4 and "paper: median %s m" % PAPER_AP_MEDIAN in s4,
              "peeploc report did not pass the files or --paper-overlay")
        proc = subprocess.run([peeploc, "report", paths[0], "-o", out4, "--format", "tiff"],
                              capture_output=True, text=True)
        check(proc.returncode == 2 and "--format tiff: unknown; valid: png, pdf, svg" in proc.stderr,
              "peeploc report --format tiff: %d %r" % (proc.returncode, proc.stderr))

    # A file without /trajectory or /world still reports.
    with h5py.File(c, "a") as f:
        del f["trajectory"]
        del f["world"]
    proc = subprocess.run([sys.executable, script, c, "-o", out2], capture_output=True, text=True)
    check(proc.returncode == 0, "report without /world failed: " + proc.stderr)

    print("report_py_test: %s" % ("FAILED (%d checks)" % len(FAILURES) if FAILURES else "OK"))
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
