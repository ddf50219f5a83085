#!/usr/bin/python3
"""A virtual X display (Xvfb) whose screen can be saved as PNG, for rviz without a monitor.

    with VirtualDisplay() as d:          # a free display number, its own frame buffer file
        subprocess.Popen(["rviz", ...], env=d.env())
        d.save_png("shot.png")           # what the screen shows now

Xvfb writes its screen as an XWD image into -fbdir; numpy reads it and zlib writes the PNG, so
nothing beyond Debian's xvfb package is needed.
"""
import os
import shutil
import struct
import subprocess
import tempfile
import time
import zlib

import numpy as np


class VirtualDisplay:
    def __init__(self, width=1280, height=800):
        self.width, self.height = width, height
        self.number = None
        self.proc = None
        self.fbdir = None

    def __enter__(self):
        if not shutil.which("Xvfb"):
            raise RuntimeError("Xvfb is not installed (apt-get install xvfb)")
        self.fbdir = tempfile.mkdtemp(prefix="uav_dqn_xvfb_")
        for number in range(90, 190):
            if os.path.exists(f"/tmp/.X{number}-lock") or os.path.exists(f"/tmp/.X11-unix/X{number}"):
                continue
            self.proc = subprocess.Popen(
                ["Xvfb", f":{number}", "-screen", "0", f"{self.width}x{self.height}x24", "-fbdir", self.fbdir,
                 "-nolisten", "tcp"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            deadline = time.time() + 10
            while time.time() < deadline and self.proc.poll() is None:
                if os.path.exists(os.path.join(self.fbdir, "Xvfb_screen0")) and \
                        os.path.exists(f"/tmp/.X11-unix/X{number}"):
                    self.number = number
                    return self
                time.sleep(0.05)
            self.proc.kill()  # taken meanwhile, or it failed: try the next number
            self.proc.wait()
        raise RuntimeError("no free X display number for Xvfb in :90..:189")

    def __exit__(self, *exc):
        if self.proc and self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.proc.kill()
        shutil.rmtree(self.fbdir, ignore_errors=True)

    def env(self):
        e = dict(os.environ)
        e["DISPLAY"] = f":{self.number}"
        e.setdefault("XDG_RUNTIME_DIR", tempfile.gettempdir())
        return e

    def pixels(self):
        """The screen as an H x W x 3 uint8 RGB array, read from Xvfb's XWD frame buffer."""
        with open(os.path.join(self.fbdir, "Xvfb_screen0"), "rb") as f:
            data = f.read()
        fields = struct.unpack(">25I", data[:100])
        header_size, version = fields[0], fields[1]
        width, height, byte_order, bits_per_pixel, bytes_per_line, ncolors = (
            fields[4], fields[5], fields[7], fields[11], fields[12], fields[19])
        if version != 7 or bits_per_pixel != 32:
            raise RuntimeError(f"unexpected XWD frame buffer (version {version}, {bits_per_pixel} bits per pixel)")
        start = header_size + 12 * ncolors
        raw = np.frombuffer(data, dtype=np.uint8, count=bytes_per_line * height, offset=start)
        px = raw.reshape(height, bytes_per_line)[:, :width * 4].reshape(height, width, 4)
        # 24-bit TrueColor in 32 bits: B, G, R, X in memory when the byte order is LSB first.
        return px[:, :, [2, 1, 0]].copy() if byte_order == 0 else px[:, :, [1, 2, 3]].copy()

    def save_png(self, path):
        write_png(path, self.pixels())


def write_png(path, rgb):
    """Writes an H x W x 3 uint8 array as PNG (atomically: a temporary file, then rename)."""
    h, w, _ = rgb.shape
    raw = b"".join(b"\x00" + rgb[y].tobytes() for y in range(h))

    def chunk(kind, payload):
        return struct.pack(">I", len(payload)) + kind + payload + struct.pack(">I", zlib.crc32(kind + payload))

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) + \
        chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
    tmp = path + ".tmp"
    with open(tmp, "wb") as f:
        f.write(png)
    os.replace(tmp, path)
