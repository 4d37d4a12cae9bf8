#!/usr/bin/env python3
"""examples/threejs draws a kiln bake as kiln view does.

Bakes the Cornell box, renders it with `kiln view --no-tonemap` and with the three.js page in headless
Chromium (SwiftShader's WebGL, the page and three served from the checkout on 127.0.0.1), at the scene's
glTF camera, the same size and exposure, once per encoding the page reads (EXR, RGBM, RGBD). Over the
pixels lit in both pictures (neither near black nor clipped) the median ratio of three.js's luminance to
kiln view's, both decoded from sRGB to linear, must be within 2% of 1.

    python3 tests/cli/threejs_test.py --kiln build/cli/kiln [--source CHECKOUT]

Exits 77 (ctest's SKIP_RETURN_CODE) without Chromium or three.js, which scripts/install-deps.sh installs.
"""
import argparse
import http.server
import shutil
import statistics
import struct
import subprocess
import sys
import tempfile
import threading
import time
import zlib
from pathlib import Path

SKIP = 77
WIDTH, HEIGHT = 256, 256
# The lit walls stay below 1 at exposure 1 (the Cornell box's light is 17 × its emissive colour, so only
# the light itself clips); pixels at or above CLIP in either picture are left out, as are those below
# DARK (linear), where one 8-bit step is several percent.
EXPOSURE = 1.0
CLIP = 250
DARK = 0.02
TOLERANCE = 0.02
RENDER_TIMEOUT_S = 30


def srgb_to_linear(code):
    c = code / 255.0
    return c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4


LINEAR = [srgb_to_linear(i) for i in range(256)]


def read_png_rgb(path):
    """The RGB bytes of an 8-bit RGB or RGBA, non-interlaced PNG (what kiln view writes), rows from the top."""
    data = Path(path).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    pos, idat = 8, b""
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 8 and colour in (2, 6) and interlace == 0, f"{path}: unsupported PNG layout"
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    channels = 3 if colour == 2 else 4
    stride = width * channels
    raw = zlib.decompress(idat)
    rows, prev = [], bytearray(stride)
    for y in range(height):
        kind = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):  # undo the PNG filter of this row
            a = line[i - channels] if i >= channels else 0
            b = prev[i]
            c = prev[i - channels] if i >= channels else 0
            if kind == 1:
                line[i] = (line[i] + a) & 255
            elif kind == 2:
                line[i] = (line[i] + b) & 255
            elif kind == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif kind == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(line)
        prev = line
    rgb = bytearray()
    for line in rows:
        for x in range(width):
            rgb += line[x * channels:x * channels + 3]
    return width, height, bytes(rgb)


def luminance_ratios(three_rgba, kiln_rgb):
    """three.js / kiln view luminance per pixel lit in both, in linear light."""
    ratios = []
    for i in range(WIDTH * HEIGHT):
        t = three_rgba[4 * i:4 * i + 3]
        k = kiln_rgb[3 * i:3 * i + 3]
        if max(t) >= CLIP or max(k) >= CLIP:
            continue
        lt = 0.2126 * LINEAR[t[0]] + 0.7152 * LINEAR[t[1]] + 0.0722 * LINEAR[t[2]]
        lk = 0.2126 * LINEAR[k[0]] + 0.7152 * LINEAR[k[1]] + 0.0722 * LINEAR[k[2]]
        if lt >= DARK and lk >= DARK:
            ratios.append(lt / lk)
    return ratios


class Server:
    """Serves the checkout (the page and .test-tools/node_modules/three) and, under /bake/, the bake, on
    127.0.0.1 at a free port; takes the page's POST to /capture."""

    def __init__(self, source, bake):
        self.done = threading.Event()
        self.capture = None  # (content type, body)
        server = self

        class Handler(http.server.SimpleHTTPRequestHandler):
            def __init__(self, *args, **kwargs):
                super().__init__(*args, directory=str(source), **kwargs)

            def translate_path(self, path):
                if path.startswith("/bake/"):
                    return str(bake / path[len("/bake/"):].split("?")[0])
                return super().translate_path(path)

            def do_POST(self):
                body = self.rfile.read(int(self.headers["Content-Length"]))
                server.capture = (self.headers["Content-Type"], body)
                self.send_response(204)
                self.end_headers()
                server.done.set()

            def log_message(self, *args):
                pass

        # .js must be served as JavaScript for module scripts; Python's table may lack it.
        Handler.extensions_map = {**Handler.extensions_map, ".js": "text/javascript", ".mjs": "text/javascript"}
        self.httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.port = self.httpd.server_address[1]
        threading.Thread(target=self.httpd.serve_forever, daemon=True).start()

    def render(self, chromium, query, profile, log):
        """Opens the page with ?query in headless Chromium and returns the RGBA bytes it posts."""
        self.done.clear()
        self.capture = None
        url = f"http://127.0.0.1:{self.port}/examples/threejs/index.html?{query}&capture=/capture"
        # SwiftShader renders WebGL on the CPU: no GPU, no display. The page posts once the frame is drawn,
        # so no timing is guessed; the timeout is only for a page that never gets there.
        with open(log, "w") as out:
            proc = subprocess.Popen([chromium, "--headless=new", "--no-sandbox", "--disable-gpu",
                                     "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--no-first-run",
                                     f"--user-data-dir={profile}", f"--window-size={WIDTH},{HEIGHT}",
                                     "--enable-logging=stderr", url], stdout=out, stderr=subprocess.STDOUT)
            try:
                posted = self.done.wait(RENDER_TIMEOUT_S)
            finally:
                proc.terminate()
                try:
                    proc.wait(10)
                except subprocess.TimeoutExpired:
                    proc.kill()
                    proc.wait()
        if not posted:
            raise AssertionError(f"the page posted nothing within {RENDER_TIMEOUT_S} s ({url}); Chromium's log:\n"
                                 + tail(log))
        kind, body = self.capture
        if kind != "application/octet-stream":
            raise AssertionError(f"the page failed ({url}):\n{body.decode(errors='replace')}")
        if len(body) != WIDTH * HEIGHT * 4:
            raise AssertionError(f"the page posted {len(body)} bytes, not {WIDTH}x{HEIGHT} RGBA")
        return body

    def close(self):
        self.httpd.shutdown()
        self.httpd.server_close()


def tail(path, lines=30):
    return "\n".join(Path(path).read_text(errors="replace").splitlines()[-lines:])


def run(cmd):
    result = subprocess.run(cmd, capture_output=True, text=True)
    if result.returncode != 0:
        raise AssertionError(f"{' '.join(map(str, cmd))} exited with {result.returncode}:\n{result.stderr}")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--kiln", required=True, help="the kiln executable")
    parser.add_argument("--source", default=Path(__file__).resolve().parents[2], type=Path,
                        help="the checkout (default: this script's)")
    args = parser.parse_args()
    source = args.source.resolve()

    chromium = shutil.which("chromium")
    three = source / ".test-tools/node_modules/three/package.json"
    missing = [what for what, ok in (("Debian's chromium", chromium), (f"three.js at {three.parent}", three.is_file()))
               if not ok]
    if missing:
        print(f"SKIP: needs {' and '.join(missing)}, which scripts/install-deps.sh installs (apt, npm)")
        return SKIP

    start = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="kiln-threejs-") as tmp:
        tmp = Path(tmp)
        bake = tmp / "baked"
        # 16 samples is enough: both pictures show the same lightmap, whatever its noise.
        run([args.kiln, "bake", source / "examples/cornell-box/cornell-box.gltf", "-o", bake, "--samples", "16",
             "--format", "exr,rgbm,rgbd", "-q"])
        view = tmp / "view.png"
        run([args.kiln, "view", bake, "--headless", "--size", f"{WIDTH}x{HEIGHT}", "--no-tonemap",
             "--exposure", str(EXPOSURE), "-o", view, "-q"])
        width, height, kiln_rgb = read_png_rgb(view)
        assert (width, height) == (WIDTH, HEIGHT), (width, height)

        server = Server(source, bake)
        failures = []
        try:
            for encoding in ("exr", "rgbm", "rgbd"):
                query = f"bake=/bake/&encoding={encoding}&size={WIDTH}x{HEIGHT}&exposure={EXPOSURE}"
                three_rgba = server.render(chromium, query, tmp / f"profile-{encoding}",
                                           tmp / f"chromium-{encoding}.log")
                ratios = luminance_ratios(three_rgba, kiln_rgb)
                # Most of the frame is lit walls; far fewer compared pixels means a wrong camera or a blank page.
                if len(ratios) < WIDTH * HEIGHT // 2:
                    failures.append(f"{encoding}: only {len(ratios)} of {WIDTH * HEIGHT} pixels are lit in both")
                    continue
                q = statistics.quantiles(ratios, n=20)
                median = statistics.median(ratios)
                print(f"{encoding}: median three.js / kiln view {median:.4f} over {len(ratios)} pixels "
                      f"(5%: {q[0]:.4f}, 95%: {q[-1]:.4f})")
                if abs(median - 1.0) > TOLERANCE:
                    failures.append(f"{encoding}: median ratio {median:.4f} is not within {TOLERANCE:.0%} of 1")
        finally:
            server.close()
    print(f"{time.monotonic() - start:.1f} s")
    for f in failures:
        print("FAIL:", f)
    return 1 if failures else 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except AssertionError as e:
        print("FAIL:", e)
        sys.exit(1)
