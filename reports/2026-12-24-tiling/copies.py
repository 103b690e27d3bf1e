# Decorrelation of a tiled start's copies: per frame, the median |vy(copy c) - vy(copy 0)|
# over the tile's grains, in units of the rms vy (sqrt(2) ~ 1.41 when uncorrelated).
import re, subprocess, sys, statistics as st
f = sys.argv[1]; nt = int(sys.argv[2]); ncopy = int(sys.argv[3])
names = subprocess.run(["h5dump", "-n", f], capture_output=True, text=True).stdout
frames = sorted(set(re.findall(r"/frames/(\d+)/vy", names)))
def load(path):
    subprocess.run(["h5dump", "-y", "-w", "0", "-d", path, "-o", "/tmp/_ds.txt", f], capture_output=True)
    return [float(v) for v in re.split(r"[,\s]+", open("/tmp/_ds.txt").read().strip()) if v]
for fr in frames:
    a = subprocess.run(["h5dump", "-a", f"/frames/{fr}/strain", f], capture_output=True, text=True).stdout
    strain = float(re.search(r"\(0\): ([-0-9.e+]+)", a).group(1))
    ids = [int(v) for v in load(f"/frames/{fr}/id")]; vy = load(f"/frames/{fr}/vy")
    V = [0.0] * len(ids)
    for i, v in zip(ids, vy): V[i] = v
    rms = (sum(x * x for x in V) / len(V)) ** 0.5
    ds = [st.median(abs(V[c * nt + g] - V[g]) for g in range(nt)) / rms for c in range(1, ncopy)]
    print(f"strain {strain:5.2f}: median |dvy|/rms over copies 1..{ncopy-1}: {st.mean(ds):.3g} (max copy {max(ds):.3g})")
