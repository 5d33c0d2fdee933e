"""regard's detectors against the two coders of the Andersson et al. (2017) benchmark.

Prints the Markdown tables of docs/accuracy.md:
  1. every preset and method as published (nothing chosen on these files), per stimulus type and
     class: sample kappa (class against the rest) and event F1 (Hooge et al. 2018 matching), mean
     over files and both coders, with the coders' agreement with each other beside them;
  2. settings chosen on labelled data, leave one participant out: for each participant the grid
     point that scores best on the other participants' files is measured on the held-out
     participant's files; the figure is the mean over the held-out files (each file is held out
     exactly once), with the in-sample best beside it so the optimism shows;
  3. the recommended settings at the development files resampled to 250, 120 and 60 Hz (nearest
     sample to each tick of the new clock: irregular steps where 500 Hz is not a multiple).

Usage: evaluate.py AGREEMENT_GRID DATA_DIR [--jobs N] [--quick]   (AGREEMENT_GRID: build/bench/agreement_grid)
"""
import argparse
import concurrent.futures
import csv
import glob
import hashlib
import json
import os
import statistics
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
MAPPING = os.path.join(HERE, "..", "data", "andersson2017.format.yaml")
CLASSES = ["fixation", "saccade", "pso", "pursuit"]
CODES = {"1": "fixation", "2": "saccade", "3": "pso", "4": "pursuit", "5": "blink"}

TEXTBOOK = ("--method ivt --set noise_reduction=false --set merge=false --set gap_fill=false "
            "--set velocity_window_ms=1 --set threshold_deg_s=50")
PUBLISHED = [
    ("textbook I-VT 50°/s (sample-to-sample, no filters)", TEXTBOOK),
    ("tobii-ivt (I-VT 30°/s, Olsen 2012)", "--preset tobii-ivt"),
    ("tobii-glasses (I-VT 100°/s)", "--preset tobii-glasses"),
    ("salvucci (I-DT 1°, 100 ms)", "--preset salvucci"),
    ("pupil-3d (I-DT 1.5°, 80-220 ms)", "--preset pupil-3d"),
    ("vr-idt (I-DT 1°, 250 ms)", "--preset vr-idt"),
    ("ivdt (I-VDT 70°/s, 1.35°, 110 ms; Komogortsev & Karpov 2013)", "--preset ivdt"),
    ("ivdt-pursuit (I-VDT 50°/s, 1°, 150 ms; tuned on these dots in-sample)", "--preset ivdt-pursuit"),
    ("nh2010 (adaptive; Nyström & Holmqvist 2010)", "--preset nh2010"),
    ("remodnav (adaptive with pursuit; Dar et al. 2021)", "--preset remodnav"),
]


def grid_adaptive(wide=False):
    """Adaptive settings around REMoDNaV's: noise factor, pursuit threshold (fixed, and relative to
    the recording's pursuit speed) and window (borders at half the pursuit's speed, where a smoothed
    step is; no median filter). `wide` also varies the border share and longer windows: it fits these
    files better and holds less well on held-out ones."""
    out = []
    for f in (3, 4, 5, 6):
        for pursuit in (0, 1.5, 2, 3, 4, 5, 6, 8):
            windows = (200, 400, 600) if wide else (200, 300, 400)
            for w in ((200,) if pursuit == 0 else windows):
                for b in ((0, 0.25, 0.5) if wide and pursuit > 0 else (0.5,)):
                    for rel in ((0,) if pursuit == 0 or wide else (0, 0.25, 0.5, 0.75)):
                        args = (f"--preset remodnav --set median_ms=0 --set noise_factor={f} "
                                f"--set pursuit_threshold_deg_s={pursuit} --set pursuit_window_ms={w} "
                                f"--set pursuit_border={b} --set pursuit_relative={rel}")
                        name = f"f={f}, pursuit {pursuit}°/s"
                        name += f" or {rel} of the recording's" if rel else ""
                        name += f" over {w} ms" + (f", border {b}" if wide else "")
                        out.append((name, args))
    return out


def grid_ivdt():
    out = []
    for v in (30, 50, 70):
        for disp in (0.7, 1.0, 1.35, 2.0):
            for dur in (80, 110, 150):
                out.append((f"I-VDT {v}°/s {disp}° {dur} ms",
                            f"--preset ivdt --set saccade_threshold_deg_s={v} --set max_dispersion_deg={disp} "
                            f"--set min_duration_ms={dur}"))
    return out


def grid_ivt():
    return [(f"I-VT {v}°/s", f"--preset tobii-ivt --set threshold_deg_s={v}") for v in (20, 30, 40, 50, 70, 100)]


def participant(path):
    return os.path.basename(path).split("_")[0]


def coder(path):
    return os.path.basename(path)[:-4].rsplit("_", 1)[1]


def read_labels(path):
    with open(path) as f:
        return [CODES.get(r["label"], "") for r in csv.DictReader(f, delimiter="\t")]


def kappa(a, b, cls):
    n = min(len(a), len(b))
    if n == 0:
        return float("nan")
    ra = sum(1 for i in range(n) if a[i] == cls)
    rb = sum(1 for i in range(n) if b[i] == cls)
    both = sum(1 for i in range(n) if a[i] == cls and b[i] == cls)
    po = (n - ra - rb + 2 * both) / n
    pe = (ra / n) * (rb / n) + (1 - ra / n) * (1 - rb / n)
    return (po - pe) / (1 - pe) if pe < 1 else float("nan")


def runs(labels, cls):
    out, i = [], 0
    while i < len(labels):
        if labels[i] != cls:
            i += 1
            continue
        j = i
        while j + 1 < len(labels) and labels[j + 1] == cls:
            j += 1
        out.append((i, j))
        i = j + 1
    return out


def event_f1(ref, det):
    """Hooge et al. (2018): each reference event takes the earliest overlapping detected one left."""
    used, matched, k = [False] * len(det), 0, 0
    for a, b in ref:
        while k < len(det) and det[k][1] < a:
            k += 1
        for j in range(k, len(det)):
            if det[j][0] > b:
                break
            if not used[j] and det[j][1] >= a:
                used[j] = True
                matched += 1
                break
    if not ref or not det:
        return float("nan")
    p, r = matched / len(det), matched / len(ref)
    return 2 * p * r / (p + r) if p + r > 0 else 0.0


def mean(values):
    values = [v for v in values if v == v]
    return statistics.mean(values) if values else float("nan")


def fmt(v):
    return "—" if v != v else f"{v:.2f}"


class Runner:
    """Runs bench's agreement_grid over (setting, file) pairs, once each, in parallel by file."""

    def __init__(self, grid_tool, jobs):
        self.tool, self.jobs, self.memo = grid_tool, jobs, {}

    def _file(self, path, settings):
        cmd = [self.tool, MAPPING, "label", path]
        out = subprocess.run(cmd, input="\n".join(settings) + "\n", check=True, capture_output=True,
                             text=True).stdout
        results = {}
        for line in out.splitlines():
            j = json.loads(line)
            cls = j["classes"]
            results[settings[j["setting"]]] = {
                c: (cls[c]["kappa"] if c in cls and cls[c]["kappa"] is not None else float("nan"),
                    cls[c]["f1"] if c in cls and cls[c]["f1"] is not None else float("nan")) for c in CLASSES}
        return path, results

    def run(self, jobs):
        """jobs: [(args, path)] -> {(args, path): {class: (kappa, f1)}}"""
        by_file = {}
        for args, path in set(jobs):
            if (args, path) not in self.memo:
                by_file.setdefault(path, []).append(args)
        with concurrent.futures.ThreadPoolExecutor(self.jobs) as pool:
            for path, results in pool.map(lambda kv: self._file(kv[0], sorted(kv[1])), by_file.items()):
                for args, r in results.items():
                    self.memo[(args, path)] = r
        return self.memo


def resample(files, rate, tmp):
    """Copies of the files at `rate` Hz: the row nearest to each tick of the new clock."""
    if rate == 500:
        return files
    out = []
    for path in files:
        dst = os.path.join(tmp, f"{rate}hz", os.path.relpath(path, os.path.dirname(os.path.dirname(path))))
        os.makedirs(os.path.dirname(dst), exist_ok=True)
        with open(path) as f:
            rows = f.read().splitlines()
        header, body = rows[0], rows[1:]
        keep, k = [], 0
        while True:
            i = round(k * 500 / rate)
            if i >= len(body):
                break
            keep.append(body[i])
            k += 1
        with open(dst, "w") as f:
            f.write("\n".join([header] + keep) + "\n")
        out.append(dst)
    return out


def coders_row(files):
    """The coders against each other, per class: kappa and event F1 (MN as reference)."""
    row = {}
    for c in CLASSES:
        ks, fs = [], []
        for mn in files:
            if coder(mn) != "MN":
                continue
            ra = mn[:-7] + "_RA.tsv"
            if ra not in files:
                continue
            a, b = read_labels(mn), read_labels(ra)
            ks.append(kappa(a, b, c))
            fs.append(event_f1(runs(a, c), runs(b, c)))
        row[c] = (mean(ks), mean(fs))
    return row


def table(title, kinds, rows):
    """rows: [(name, {kind: {class: (kappa, f1)}})]"""
    print(f"\n{title}\n")
    head = "| setting |"
    for k in kinds:
        for c in CLASSES:
            head += f" {k}: {c} κ / F1 |"
    print(head)
    print("|---|" + "---|" * (len(kinds) * len(CLASSES)))
    for name, by_kind in rows:
        line = f"| {name} |"
        for k in kinds:
            for c in CLASSES:
                kap, f1 = by_kind[k][c]
                line += f" {fmt(kap)} / {fmt(f1)} |"
        print(line)


def scores(results, args, files):
    """Mean kappa and F1 per class over files."""
    return {c: (mean([results[(args, f)][c][0] for f in files]), mean([results[(args, f)][c][1] for f in files]))
            for c in CLASSES}


def objective(results, args, files_by_kind):
    """What the tuning maximises: fixation kappa on pictures; on dots the mean of fixation and
    pursuit kappa; over both, the mean of the two kinds' figures."""
    parts = []
    for kind, files in files_by_kind.items():
        if not files:
            continue
        fix = mean([results[(args, f)]["fixation"][0] for f in files])
        if kind == "dots":
            parts.append(0.5 * (fix + mean([results[(args, f)]["pursuit"][0] for f in files])))
        else:
            parts.append(fix)
    return mean(parts)


def lopo(results, grid, files_by_kind):
    """Leave one participant out: returns (held-out scores per kind, in-sample best name, chosen per fold)."""
    everyone = sorted({participant(f) for fs in files_by_kind.values() for f in fs})
    held = {k: [] for k in files_by_kind}  # (args, file) measured on held-out files
    chosen = []
    for p in everyone:
        train = {k: [f for f in fs if participant(f) != p] for k, fs in files_by_kind.items()}
        best = max(grid, key=lambda g: objective(results, g[1], train))
        chosen.append((p, best[0]))
        for k, fs in files_by_kind.items():
            held[k] += [(best[1], f) for f in fs if participant(f) == p]
    held_scores = {}
    for k, pairs in held.items():
        held_scores[k] = {c: (mean([results[j][c][0] for j in pairs]), mean([results[j][c][1] for j in pairs]))
                          for c in CLASSES}
    in_sample = max(grid, key=lambda g: objective(results, g[1], files_by_kind))
    return held_scores, in_sample, chosen


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("grid_tool")
    ap.add_argument("data")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 2)
    ap.add_argument("--quick", action="store_true", help="published settings only, no tuning, no rates")
    a = ap.parse_args()
    if not os.access(a.grid_tool, os.X_OK):
        sys.exit(f"evaluate: {a.grid_tool}: no such program (build it: cmake --build build --target agreement_grid)")
    if not os.path.isdir(a.data):
        sys.exit(f"evaluate: {a.data}: no such folder (the benchmark's dots/ and img/ files; set REGARD_DATA_DIR)")
    kinds = sorted(d for d in os.listdir(a.data) if os.path.isdir(os.path.join(a.data, d)))
    files = {k: sorted(glob.glob(os.path.join(a.data, k, "*.tsv"))) for k in kinds}
    with tempfile.TemporaryDirectory() as tmp:
        runner = Runner(a.grid_tool, a.jobs)
        everything = [f for k in kinds for f in files[k]]
        results = runner.run([(args, f) for _, args in PUBLISHED for f in everything])
        rows = [("coder MN vs coder RA", {k: coders_row(files[k]) for k in kinds})]
        rows += [(name, {k: scores(results, args, files[k]) for k in kinds}) for name, args in PUBLISHED]
        table("Published settings (nothing chosen on these files):", kinds, rows)
        if a.quick:
            return
        grids = {"adaptive": grid_adaptive(), "adaptive, wide grid": grid_adaptive(wide=True), "I-VDT": grid_ivdt(),
                 "I-VT": grid_ivt()}
        results = runner.run([(args, f) for g in grids.values() for _, args in g for f in everything])
        rows = []
        picks = {}
        for gname, grid in grids.items():
            for scope in kinds + ["both"]:
                by_kind = {k: files[k] for k in kinds} if scope == "both" else {scope: files[scope]}
                held, best, chosen = lopo(results, grid, by_kind)
                picks[(gname, scope)] = (best, chosen)
                row = {k: held.get(k, {c: (float("nan"),) * 2 for c in CLASSES}) for k in kinds}
                rows.append((f"{gname}, tuned on {scope}: held out", row))
                rows.append((f"{gname}, tuned on {scope}: in-sample best ({best[0]})",
                             {k: scores(results, best[1], files[k]) if k in by_kind else
                              {c: (float("nan"),) * 2 for c in CLASSES} for k in kinds}))
        table("Chosen on labelled data, leave one participant out (held out) and in-sample:", kinds, rows)
        recommended = [("adaptive-static (the adaptive grid's choice on img)", "--preset adaptive-static"),
                       ("adaptive-moving (the adaptive grid's choice on dots)", "--preset adaptive-moving")]
        results = runner.run([(args, f) for _, args in recommended for f in everything])
        table("The presets made of those choices (in-sample: read the held-out rows above as their figure):", kinds,
              [(name, {k: scores(results, args, files[k]) for k in kinds}) for name, args in recommended])
        print("\nChoices per held-out participant:\n")
        for (gname, scope), (best, chosen) in picks.items():
            print(f"- {gname} on {scope}: " + "; ".join(f"{p}: {name}" for p, name in chosen))
        # Rates.
        rate_rows = []
        for rate in (500, 250, 120, 60):
            rfiles = {k: resample(files[k], rate, tmp) for k in kinds}
            settings = [("textbook I-VT", TEXTBOOK), ("tobii-ivt", "--preset tobii-ivt"),
                        ("ivdt-pursuit", "--preset ivdt-pursuit"), ("remodnav", "--preset remodnav"),
                        ("adaptive-static", "--preset adaptive-static"),
                        ("adaptive-moving", "--preset adaptive-moving")]
            res = runner.run([(args, f) for _, args in settings for k in kinds for f in rfiles[k]])
            for name, args in settings:
                rate_rows.append((f"{rate} Hz: {name}", {k: scores(res, args, rfiles[k]) for k in kinds}))
        table("At other sampling rates (the development files resampled):", kinds, rate_rows)


if __name__ == "__main__":
    sys.exit(main())
