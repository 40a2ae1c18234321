#!/usr/bin/python3
"""scripts/report in a real browser (headless Chromium over the DevTools protocol): the report of
a fake sweep with test videos (and, given the acerac program, of a real run filmed by `train
--record-every`) loads with no console error, shows its plots, every video has the
duration ffprobe measures, a screenshot is not blank, and the HTML needs nothing outside itself
(embedded) or outside its folder (--videos copy). A broken page must fail the same checks, so
they can fail. Chromium and ffmpeg are required (scripts/setup installs them); missing ones fail
the test."""
import html.parser
import io
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
REPORT = os.path.join(ROOT, "scripts", "report")
sys.path.insert(0, HERE)
import headless_chromium  # noqa: E402

fails = 0


def check(ok, what):
    global fails
    print(("ok: " if ok else "FAIL: ") + what, flush=True)
    fails += 0 if ok else 1


chromium = headless_chromium.find_chromium()
missing = [n for n, p in (("chromium", chromium), ("ffmpeg", shutil.which("ffmpeg")),
                          ("ffprobe", shutil.which("ffprobe"))) if not p]
if missing:
    print(f"FAIL: {', '.join(missing)} not installed; run scripts/setup (as root) to install "
          "chromium and ffmpeg")
    sys.exit(1)
try:
    from PIL import Image
except ImportError:
    print("FAIL: python3-pil not installed; run scripts/setup (as root)")
    sys.exit(1)


def make_video(path, seconds, size, codec):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    enc = ["-c:v", "libx264", "-pix_fmt", "yuv420p", "-movflags", "+faststart"] \
        if codec == "h264" else ["-c:v", "libvpx-vp9", "-b:v", "200k"]
    subprocess.run(["ffmpeg", "-hide_banner", "-loglevel", "error", "-y", "-f", "lavfi", "-i",
                    f"testsrc=duration={seconds}:size={size}:rate=25"] + enc + [path], check=True)


def probe_duration(path):
    out = subprocess.run(["ffprobe", "-v", "error", "-show_entries", "format=duration", "-of",
                          "csv=p=0", path], capture_output=True, text=True, check=True).stdout
    return float(out.strip())


def write_results(folder, returns):
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, "results.csv"), "w") as f:
        f.write("time_step,eval_return_mean,eval_return_std,eval_length_mean,wall_time_s,"
                "eval_action_msd,eval_action_hf_power,train_action_msd,train_action_hf_power\n")
        for i, ret in enumerate(returns):
            f.write(f"{i * 1000},{ret},1,1000,{i},0.1,0.2,{'nan' if i == 0 else 0.3},0.4\n")


class Sources(html.parser.HTMLParser):
    """Every src/href/poster/data attribute value of the page."""
    def __init__(self):
        super().__init__()
        self.refs = []

    def handle_starttag(self, tag, attrs):
        self.refs += [(tag, v) for k, v in attrs if k in ("src", "href", "poster", "data") and v]


def refs_of(path):
    parser = Sources()
    parser.feed(open(path, encoding="utf-8").read())
    return parser.refs


def blank_share(png):
    """Share of pixels that differ from the top-left one, and the number of distinct colours."""
    img = Image.open(io.BytesIO(png)).convert("RGB")
    bg = img.getpixel((0, 0))
    colors = img.getcolors(maxcolors=1 << 20)
    same = sum(n for n, c in colors if c == bg)
    return 1 - same / (img.width * img.height), len(colors)


def expect_good_page(path, videos, what):
    """videos: expected (duration from ffprobe, width, height) in page order."""
    try:
        r = headless_chromium.check_page(path, chromium)
    except Exception as e:  # noqa: BLE001 -- report any browser failure as a test failure
        check(False, f"{what}: browser failed: {e}")
        return
    check(not r["errors"], f"{what}: no console errors {r['errors']}")
    check(len(r["images"]) == 2 and all(i["complete"] and i["width"] > 100 and i["height"] > 100
                                        for i in r["images"]),
          f"{what}: both plots decoded {r['images']}")
    check(len(r["videos"]) == len(videos), f"{what}: {len(videos)} video elements")
    for v, (dur, w, h) in zip(r["videos"], videos):
        check(isinstance(v["duration"], (int, float)) and v["duration"] > 0 and
              abs(v["duration"] - dur) < 0.1 and (v["width"], v["height"]) == (w, h)
              and v["error"] is None,
              f"{what}: video plays metadata: duration {v['duration']} (ffprobe {dur:.3f}), "
              f"{v['width']}x{v['height']} (want {w}x{h}), error {v['error']}")
    share, ncolors = blank_share(r["screenshot"])
    check(share > 0.05 and ncolors > 50,
          f"{what}: screenshot not blank ({share:.1%} non-background pixels, {ncolors} colours)")


tmp = tempfile.mkdtemp(prefix="acerac-report-test-")
sweep = os.path.join(tmp, "sweep")
write_results(f"{sweep}/Hopper/acerac/seed0", [10, 200, 400, 500])
write_results(f"{sweep}/Hopper/acerac/seed1", [12, 150, 380, 520])
write_results(f"{sweep}/Hopper/sac/seed0", [11, 100, 250, 300])
make_video(f"{sweep}/Hopper/acerac/seed0/videos/step1000.mp4", 2, "320x240", "h264")
make_video(f"{sweep}/Hopper/acerac/seed0/videos/step3000.mp4", 3, "160x120", "h264")
make_video(f"{sweep}/Hopper/sac/seed0/videos/step3000.webm", 1.5, "200x100", "vp9")
with open(f"{sweep}/Hopper/sac/seed0/videos/notes.txt", "w") as f:
    f.write("not a video\n")
videos = [(probe_duration(f"{sweep}/Hopper/{p}"), w, h) for p, w, h in
          (("acerac/seed0/videos/step1000.mp4", 320, 240),
           ("acerac/seed0/videos/step3000.mp4", 160, 120),
           ("sac/seed0/videos/step3000.webm", 200, 100))]

# --- embedded: one file, every resource a data: URI; opened from another folder
res = subprocess.run([REPORT, sweep], capture_output=True, text=True)
report = f"{sweep}/report.html"
check(res.returncode == 0 and os.path.isfile(report), f"report written {res.stderr.strip()}")
refs = refs_of(report)
check(refs and all(v.startswith("data:") for _, v in refs),
      f"embedded report refers to nothing outside itself ({len(refs)} refs: "
      f"{sorted({t for t, _ in refs})})")
alone = os.path.join(tmp, "elsewhere")
os.makedirs(alone)
shutil.copy(report, alone)
expect_good_page(os.path.join(alone, "report.html"), videos, "embedded report")

# --- copied videos: relative paths that stay inside the report's folder
out = os.path.join(tmp, "copy", "r.html")
res = subprocess.run([REPORT, sweep, "--videos", "copy", "--out", out], capture_output=True,
                     text=True)
check(res.returncode == 0, f"report --videos copy {res.stderr.strip()}")
vrefs = [v for t, v in refs_of(out) if t == "video"]
check(len(vrefs) == 3 and all(v.startswith("r_files/") for v in vrefs) and
      all(os.path.isfile(os.path.join(tmp, "copy", v)) for v in vrefs),
      f"copied videos linked relatively: {vrefs}")
moved = os.path.join(tmp, "moved")
shutil.move(os.path.join(tmp, "copy"), moved)
expect_good_page(os.path.join(moved, "r.html"), videos, "report with copied videos, moved")

# --- one run folder: algo and env from its config.ini, its own video only
with open(f"{sweep}/Hopper/sac/seed0/config.ini", "w") as f:
    f.write('algo = "sac"\nenv = "Hopper"\n')
res = subprocess.run([REPORT, f"{sweep}/Hopper/sac/seed0", "--out", f"{tmp}/run.html"],
                     capture_output=True, text=True)
text = open(f"{tmp}/run.html").read() if res.returncode == 0 else ""
check([t for t, _ in refs_of(f"{tmp}/run.html")].count("video") == 1 if text else False,
      f"report of one run folder has its one video {res.stderr.strip()}")
check("<td>Hopper</td><td>sac</td>" in text, "one run folder: env and algo from config.ini")

# --- a real run: `acerac train --record-every` films its evaluations, the report plays them
if len(sys.argv) > 1:
    real = os.path.join(tmp, "real")
    res = subprocess.run([sys.argv[1], "train", "--algo", "random", "--env", "Hopper", "--steps",
                          "2000", "--eval-every", "1000", "--eval-episodes", "1",
                          "--record-every", "1000", "--run-dir", real],
                         capture_output=True, text=True)
    filmed = sorted(os.listdir(os.path.join(real, "videos"))) if res.returncode == 0 else []
    check(filmed == ["step0.mp4", "step1000.mp4", "step2000.mp4"],
          f"train --record-every 1000 filmed steps 0, 1000, 2000: {filmed} {res.stderr[-300:]}")
    if filmed:
        res = subprocess.run([REPORT, real], capture_output=True, text=True)
        check(res.returncode == 0, f"report of the filmed run {res.stderr.strip()}")
        expect_good_page(os.path.join(real, "report.html"),
                         [(probe_duration(os.path.join(real, "videos", v)), 480, 360)
                          for v in filmed], "report of a filmed training run")

# --- many runs with long labels: wide tables scroll in their own box, never the 1200-px page
wide = os.path.join(tmp, "wide")
for group in ("rllib", "defaults", "noise-value-critic", "finer-time-scale"):
    for env in ("Hopper", "HalfCheetah", "Walker2D"):
        for algo in ("acerac", "sac", "ppo", "td3"):
            write_results(f"{wide}/{group}/{env}/{algo}/seed0", [10, 200, 400])
res = subprocess.run([REPORT, wide], capture_output=True, text=True)
check(res.returncode == 0, f"report of 48 nested runs {res.stderr.strip()}")
page = headless_chromium.check_page(f"{wide}/report.html", chromium, width=1200)
check(page["pageOverflow"] == 0 and not page["errors"],
      f"1200-px window: the page does not scroll sideways ({page['pageOverflow']} px too wide)")
# The same page without the tables' own scrolling is wider than the window: the check can fail.
unboxed = f"{wide}/unboxed.html"
with open(f"{wide}/report.html", encoding="utf-8") as f, open(unboxed, "w") as g:
    g.write(f.read().replace("display:block;max-width:100%;overflow-x:auto", ""))
over = headless_chromium.check_page(unboxed, chromium, width=1200)["pageOverflow"]
check(over > 0, f"without the tables' own scrolling the page is {over} px too wide")

# --- the checks can fail: a broken page and a blank page
broken = os.path.join(tmp, "broken.html")
with open(broken, "w") as f:
    f.write("<!DOCTYPE html><html><head><title>x</title></head><body><p>broken</p>"
            "<script>console.error('deliberate');</script><script>noSuchFunction();</script>"
            "<img src='missing.png'><video preload=metadata src='data:video/mp4;base64,AAAAAAAA'>"
            "</video></body></html>")
r = headless_chromium.check_page(broken, chromium)
print("broken page:", r["errors"], r["videos"])
check(any("deliberate" in e for e in r["errors"]) and
      any("noSuchFunction" in e for e in r["errors"]) and
      any("missing.png" in e for e in r["errors"]),
      "broken page: console.error, exception and failed load all reported")
check(len(r["videos"]) == 1 and not (isinstance(r["videos"][0]["duration"], (int, float)) and
                                     r["videos"][0]["duration"] > 0),
      f"broken page: bad video has no positive duration ({r['videos']})")
blank = os.path.join(tmp, "blank.html")
with open(blank, "w") as f:
    f.write("<!DOCTYPE html><html><head><title>blank</title></head><body></body></html>")
share, ncolors = blank_share(headless_chromium.check_page(blank, chromium)["screenshot"])
check(share < 0.01, f"blank page's screenshot counts as blank ({share:.1%}, {ncolors} colours)")

# --- bad input
res = subprocess.run([REPORT, os.path.join(tmp, "elsewhere")], capture_output=True, text=True)
check(res.returncode == 2 and "no results.csv" in res.stderr,
      f"folder without runs refused: {res.stderr.strip()}")

shutil.rmtree(tmp, ignore_errors=True)
print(f"{fails} failure(s)")
sys.exit(1 if fails else 0)
