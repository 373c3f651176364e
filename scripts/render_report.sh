#!/usr/bin/env bash
# Render check of a report (issue 14): checks the figures of DIR/report.html without a browser
# (as many inline SVG figures as report.md lists, each with a plotted element, no id repeated
# in the page), then renders the page with headless Chromium to DIR/report.png (WIDTH wide),
# DIR/report_phone.png (390 px, a phone) and DIR/report.pdf (--print-to-pdf), and fails if a
# figure is missing or empty, a screenshot comes out blank, or the PDF has no page.
#
#   scripts/render_report.sh DIR [WIDTH HEIGHT]     (default 1200 x 4000 pixels)
#
# With pdftoppm on PATH (Debian poppler-utils) the PDF's pages also become
# DIR/report_pdf-<n>.png, to look at. Installs the Debian package `chromium` with apt-get when
# no chromium is on PATH (as root, or through sudo). Exit codes: 0 rendered and checked; 1 a
# check failed; 2 usage (no DIR/report.html). The broken-reference check (anchors, files,
# external URLs, balanced SVG, repeated ids) needs no browser: it is
# report::check_report_references, run by `bedwave report` and by ctest (AppReportRefs.*).
set -euo pipefail

if [ $# -lt 1 ] || [ ! -f "$1/report.html" ]; then
  echo "usage: $0 DIR [WIDTH HEIGHT]   (DIR must contain report.html)" >&2
  exit 2
fi
dir=$(cd "$1" && pwd)
width=${2:-1200}
height=${3:-4000}

python3 - "$dir" <<'PYEOF' || exit 1
import os, re, sys
from html.parser import HTMLParser
d = sys.argv[1]
html = open(os.path.join(d, "report.html"), encoding="utf-8").read()
md_path = os.path.join(d, "report.md")
md = open(md_path, encoding="utf-8").read() if os.path.exists(md_path) else None

class Figures(HTMLParser):
    def __init__(self):
        super().__init__()
        self.figs, self.cur, self.ids, self.dups = [], None, set(), set()
    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            (self.dups if a["id"] in self.ids else self.ids).add(a["id"])
        if tag == "figure":
            self.cur = {"id": a.get("id", "?"), "svg": 0, "plots": 0, "in_plot": False}
            self.figs.append(self.cur)
        elif self.cur is not None:
            if tag == "svg":
                self.cur["svg"] += 1
            # gnuplot puts every plot (curve, points, image) in a <g id="...gnuplot_plot_<n>">.
            if tag == "g" and "gnuplot_plot_" in a.get("id", ""):
                self.cur["in_plot"] = True
            if self.cur["in_plot"] and tag in ("path", "use", "image", "polyline", "polygon"):
                self.cur["plots"] += 1
    handle_startendtag = handle_starttag
    def handle_endtag(self, tag):
        if tag == "figure":
            self.cur = None

p = Figures()
p.feed(html)
bad = []
if md is not None:
    listed = re.findall(r"!\[[^\]]*\]\(figures/([^)]+)\.svg\)", md)
    if len(listed) != len(p.figs):
        bad.append(f"report.md lists {len(listed)} figures, report.html has {len(p.figs)}")
for f in p.figs:
    if f["svg"] != 1:
        bad.append(f"{f['id']}: {f['svg']} inline SVGs instead of 1")
    elif f["plots"] == 0:
        bad.append(f"{f['id']}: empty (nothing plotted)")
if p.dups:
    bad.append("ids repeated in the page: " + ", ".join(sorted(p.dups)[:10]))
for b in bad:
    print("render_report:", b, file=sys.stderr)
if not bad:
    print(f"render_report: {len(p.figs)} figures, none empty, ids unique")
sys.exit(1 if bad else 0)
PYEOF

browser=""
for b in chromium chromium-browser; do
  if command -v "$b" > /dev/null 2>&1; then browser=$b; break; fi
done
if [ -z "$browser" ]; then
  echo "render_report: chromium not found, installing the Debian package chromium" >&2
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends chromium
  browser=chromium
fi

out="$dir/report.png"
phone="$dir/report_phone.png"
pdf="$dir/report.pdf"
rm -f "$out" "$phone" "$pdf" "$dir"/report_pdf-*.png
# --no-sandbox: the sandbox refuses to run as root (containers, CI). A private profile directory
# keeps the user's profile out of it; --virtual-time-budget lets the page finish layout.
profile=$(mktemp -d)
trap 'rm -rf "$profile"' EXIT
chrome() {
  "$browser" --headless --no-sandbox --disable-gpu --hide-scrollbars \
    --user-data-dir="$profile" --virtual-time-budget=5000 "$@" "file://$dir/report.html" \
    > "$profile/chromium.log" 2>&1 || {
    echo "render_report: $browser failed:" >&2
    tail -20 "$profile/chromium.log" >&2
    exit 1
  }
}
chrome --window-size="$width,$height" --screenshot="$out"
chrome --window-size="390,$height" --screenshot="$phone"
chrome --no-pdf-header-footer --print-to-pdf="$pdf"
for f in "$out" "$phone" "$pdf"; do
  if [ ! -s "$f" ]; then
    echo "render_report: $f not written" >&2
    exit 1
  fi
done
pages=$(grep -a -o '/Type */Pages\?' "$pdf" | grep -c 'Page$' || true)
if [ "${pages:-0}" -lt 1 ]; then
  echo "render_report: $pdf has no page" >&2
  exit 1
fi
echo "render_report: $pdf, $pages pages"
if command -v pdftoppm > /dev/null 2>&1; then
  pdftoppm -r 40 -png "$pdf" "$dir/report_pdf"
fi

# Blank page check: the share of pixels that are not (near) white. Python's standard library
# reads the PNG (zlib + row filters), so nothing else is needed.
for shot in "$out" "$phone"; do
python3 - "$shot" <<'EOF' || { echo "render_report: $shot looks blank" >&2; exit 1; }
import struct, sys, zlib

def pixels(path):
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, w = 8, b"", 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, ctype = struct.unpack(">IIBB", body[:10])
            assert depth == 8 and ctype in (2, 6), "8-bit RGB(A) expected"
            bpp = 3 if ctype == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw = zlib.decompress(idat)
    stride = w * bpp
    prev = bytearray(stride)
    rows = []
    i = 0
    for _ in range(h):
        f = raw[i]; line = bytearray(raw[i + 1:i + 1 + stride]); i += 1 + stride
        for x in range(stride):
            a = line[x - bpp] if x >= bpp else 0
            b = prev[x]
            c = prev[x - bpp] if x >= bpp else 0
            if f == 1: line[x] = (line[x] + a) & 255
            elif f == 2: line[x] = (line[x] + b) & 255
            elif f == 3: line[x] = (line[x] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c; pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else (b if pb <= pc else c))) & 255
        rows.append(line); prev = line
    return w, h, bpp, rows

w, h, bpp, rows = pixels(sys.argv[1])
ink = 0
total = 0
for line in rows[::4]:  # every 4th row: enough to tell text and figures from a blank page
    for x in range(0, w * bpp, bpp * 4):
        total += 1
        if min(line[x], line[x + 1], line[x + 2]) < 200:
            ink += 1
share = ink / max(total, 1)
print(f"render_report: {w}x{h} px, {100 * share:.2f} % non-white")
# A rendered report (title, tables, figures) has well over 1 % ink; a blank or error page
# (white, or a one-line message) has less.
sys.exit(0 if share > 0.01 else 1)
EOF
done
echo "render_report: wrote $out, $phone, $pdf"
