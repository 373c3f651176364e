#!/usr/bin/env bash
# Render check of a report: renders DIR/report.html with headless Chromium to DIR/report.png and
# fails if the page comes out blank.
#
#   scripts/render_report.sh DIR [WIDTH HEIGHT]     (default 1200 x 4000 pixels)
#
# Installs the Debian package `chromium` with apt-get when no chromium is on PATH (as root, or
# through sudo). Exit codes: 0 rendered and not blank; 1 render failed or blank page; 2 usage
# (no DIR/report.html). The broken-reference check (anchors, files, external URLs, balanced
# SVG) needs no browser: it is compare::check_report_references, run by `bedwave report` and by
# ctest (AppReportRefs.*).
set -euo pipefail

if [ $# -lt 1 ] || [ ! -f "$1/report.html" ]; then
  echo "usage: $0 DIR [WIDTH HEIGHT]   (DIR must contain report.html)" >&2
  exit 2
fi
dir=$(cd "$1" && pwd)
width=${2:-1200}
height=${3:-4000}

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
rm -f "$out"
# --no-sandbox: the sandbox refuses to run as root (containers, CI). A private profile directory
# keeps the user's profile out of it; --virtual-time-budget lets the page finish layout.
profile=$(mktemp -d)
trap 'rm -rf "$profile"' EXIT
"$browser" --headless --no-sandbox --disable-gpu --hide-scrollbars \
  --user-data-dir="$profile" --virtual-time-budget=5000 \
  --window-size="$width,$height" --screenshot="$out" "file://$dir/report.html" \
  > "$profile/chromium.log" 2>&1 || {
  echo "render_report: $browser failed:" >&2
  tail -20 "$profile/chromium.log" >&2
  exit 1
}
if [ ! -s "$out" ]; then
  echo "render_report: no screenshot written" >&2
  exit 1
fi

# Blank page check: the share of pixels that are not (near) white. Python's standard library
# reads the PNG (zlib + row filters), so nothing else is needed.
python3 - "$out" <<'EOF' || { echo "render_report: $out looks blank" >&2; exit 1; }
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
echo "render_report: wrote $out"
