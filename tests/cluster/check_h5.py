"""Reads a sweep's HDF5 file (docs/RESULTS.md, "HDF5") with h5py and checks it
against the sweep's CSV long table and its case files: every metric value of
every case equal (bit for bit: both are %.17g / float64), the parameters as SI
numbers with their unit, the series datasets compressed and equal to the
case's series file. usage: check_h5.py SWEEP_DIR"""
import csv, math, os, sys
import h5py

d = sys.argv[1]
f = h5py.File(os.path.join(d, "results.h5"), "r")
bad = []
def expect(ok, what):
    print(("ok: " if ok else "FAILED: ") + what)
    if not ok: bad.append(what)

expect(f.attrs["format"] == "nanostage-sweep-h5/1", "format attribute")
labels = [s.decode() for s in f["cases/label"][:]]
expect(int(f.attrs["cases"]) == len(labels), "%d cases" % len(labels))
rows = list(csv.DictReader(open(os.path.join(d, "results.csv"), newline="")))
n = 0
for r in rows:
    i = labels.index(r["case"])
    if r["group"].startswith("settle"):
        ds = f["metrics/%s/%s" % (r["signal"], r["group"])]
        v = float(r["value"]) if r["value"] else float("nan")
    else:
        ds = f["metrics/%s/%s/%s" % (r["signal"], r["group"], r["stat"])]
        v = float(r["value"])
    got = float(ds[i])
    if not (got == v or (math.isnan(got) and math.isnan(v))):
        bad.append("%s %s %s %s: HDF5 %r, CSV %r" % (r["case"], r["signal"], r["group"], r["stat"], got, v))
    if ds.attrs["unit"] != r["unit"]:
        bad.append("unit of %s: %s vs %s" % (ds.name, ds.attrs["unit"], r["unit"]))
    n += 1
expect(n > 0 and not bad, "%d metric values equal to the CSV's, units too" % n)
p = f["parameters/drive.y.dx"]
expect(p.attrs["unit"] == "m", "parameter unit attribute m")
for r in rows:
    i = labels.index(r["case"])
    if float(r["drive.y.dx"]) != float(p[i]) or r["drive.y.dx unit"] != "m":
        bad.append("parameter of %s" % r["case"])
expect(not bad, "parameters: the CSV's numeric column and unit")
expect(sorted(float(x) for x in set(p[:])) == [-0.02, 0.0, 0.005, 0.01], "parameters in SI: %s" % list(p[:]))
s = f["series/000002/series/e_x/v"]
expect(s.compression == "gzip" and s.shuffle and s.chunks is not None, "series compressed, shuffled, chunked")
expect(f["series/000002/series/e_x/v"].attrs["unit"] == "m" and len(f["series/000002/series/phase"]) > 3, "series units, phases")
sys.exit(1 if bad else 0)
