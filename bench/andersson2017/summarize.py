"""Summarize `regard agreement --json` outputs into the docs/accuracy.md table.

Fixation-versus-rest sample kappa and fixation event F1 (Hooge et al. 2018 matching), mean over the
files of each stimulus type and both coders; plus the coders' agreement with each other, computed
here from the label columns (files of one recording may differ by up to 3 samples: aligned by index).
"""
import csv
import glob
import json
import os
import statistics
import sys


def kappa(a, b, cls):
    n = min(len(a), len(b))
    both = sum(1 for i in range(n) if a[i] == cls and b[i] == cls)
    ra = sum(1 for i in range(n) if a[i] == cls)
    rb = sum(1 for i in range(n) if b[i] == cls)
    neither = n - ra - rb + both
    po = (both + neither) / n
    pa, pb = ra / n, rb / n
    pe = pa * pb + (1 - pa) * (1 - pb)
    return (po - pe) / (1 - pe) if pe < 1 else float("nan")


def mean(values):
    values = [v for v in values if v == v]  # drop NaN (a file where a class is absent for both)
    return f"{statistics.mean(values):.2f}" if values else "n/a"


def labels(path):
    with open(path) as f:
        return [row["label"] for row in csv.DictReader(f, delimiter="\t")]


def main():
    tmp, data = sys.argv[1], sys.argv[2]
    settings = [line.rstrip("\n").split("|")[0] for line in open(os.path.join(tmp, "settings.txt"))]
    kinds = sorted(os.path.basename(d) for d in glob.glob(os.path.join(data, "*")) if os.path.isdir(d))
    print("| setting | " + " | ".join(f"{k}: fixation kappa | {k}: fixation F1 | {k}: pursuit kappa" for k in kinds) + " |")
    print("|---|" + "---|" * (3 * len(kinds)))
    row = ["coder MN vs coder RA"]
    for k in kinds:
        ks, kp = [], []
        for mn in sorted(glob.glob(os.path.join(data, k, "*_MN.tsv"))):
            ra = mn[:-7] + "_RA.tsv"
            if os.path.exists(ra):
                a, b = labels(mn), labels(ra)
                ks.append(kappa(a, b, "1"))
                kp.append(kappa(a, b, "4"))
        row += [mean(ks), "—", mean(kp)]
    print("| " + " | ".join(row) + " |")
    for i, name in enumerate(settings):
        row = [name]
        for k in kinds:
            fk, ff, pk = [], [], []
            for f in sorted(glob.glob(os.path.join(data, k, "*.tsv"))):
                j = json.load(open(os.path.join(tmp, f"{i}.{os.path.basename(f)}.json")))
                fix = j["classes"].get("fixation", {})
                if fix.get("kappa") is not None:
                    fk.append(fix["kappa"])
                if fix.get("f1") is not None:
                    ff.append(fix["f1"])
                pur = j["classes"].get("pursuit")
                if pur and pur.get("kappa") is not None:
                    pk.append(pur["kappa"])
            row += [mean(fk), mean(ff), mean(pk)]
        print("| " + " | ".join(row) + " |")

    # The same fixation kappa against each coder separately.
    print()
    print("| setting | " + " | ".join(f"{k}: vs {c}" for k in kinds for c in ("MN", "RA")) + " |")
    print("|---|" + "---|" * (2 * len(kinds)))
    for i, name in enumerate(settings):
        row = [name]
        for k in kinds:
            for coder in ("MN", "RA"):
                fk = []
                for f in sorted(glob.glob(os.path.join(data, k, f"*_{coder}.tsv"))):
                    j = json.load(open(os.path.join(tmp, f"{i}.{os.path.basename(f)}.json")))
                    fix = j["classes"].get("fixation", {})
                    if fix.get("kappa") is not None:
                        fk.append(fix["kappa"])
                row.append(mean(fk))
        print("| " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()
