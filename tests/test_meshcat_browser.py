"""A Meshcat recording written by Simulate, opened in headless Chromium, draws the scene.

Chromium renders WebGL with SwiftShader (software GL, no GPU). The checks read the
screenshot's pixels: the wall's beige, the rotors' red and blue, and enough structure
that a blank page or a page whose WebGL failed is rejected.
"""

from __future__ import annotations

import base64
import os
import re
import shutil
import signal
import struct
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest
from matplotlib import image
from required_tools import needs_tool

from hexsep.scenario import LoadScenario
from hexsep.simulate import Simulate

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
CHROMIUM_FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--enable-unsafe-swiftshader",  # opt in to software WebGL (the silent fallback is deprecated)
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--disable-quic",
    "--window-size=800,600",
]
LOAD_TIME = 4000  # [ms] of virtual time for the page to load before the animation's end
CHROMIUM_TIMEOUT = 60  # [s] of wall time for one screenshot (a loaded 2-core machine took over 30)
CHROMIUM_ATTEMPTS = 2

MIN_CENTRE_STD = 0.03  # a drawn scene's centre is ~0.07; a blank page's is 0
MIN_COLOURS = 50  # distinct 5-bit RGB colours; a drawn scene has > 100, a blank page 1
MIN_WALL_FRACTION = 0.02  # of the image in the wall's beige; the default camera shows ~0.18
MIN_ROTOR_PIXELS = 20  # red (front) and blue (back) rotor pixels each
MIN_VEHICLE_SPAN = 100  # [px] of 800 the hovering vehicle spans (measured 127 at 10 s of wind_45;
#                         39 with the earlier camera 5 m back)
VEHICLE_GAP = 15  # [px] rotor pixels closer than this belong to one drawn vehicle
ARROW_RIM = 4  # [px] around the wind arrow's light blue, its darker rim

pytestmark = pytest.mark.browser
needs_chromium = needs_tool(
    CHROMIUM is not None, "headless chromium is not installed (Debian: apt-get install chromium)"
)


def run_chromium(command: list[str], *, timeout: float) -> subprocess.CompletedProcess | None:
    """Runs ``command`` in its own process group; kills the group and returns None on timeout."""
    with subprocess.Popen(
        command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True
    ) as process:
        try:
            stdout, stderr = process.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGKILL)
            process.communicate()
            return None
    return subprocess.CompletedProcess(command, process.returncode, stdout, stderr)


def screenshot(page: Path, png: Path, *, animation_time: float = 0.0, flags=()) -> np.ndarray:
    """Opens ``page`` in headless Chromium; returns the screenshot, (600, 800, 3) RGB in [0, 1].

    The virtual-time budget lets the recording play ``animation_time`` [s] to its last frame.
    Chromium takes 2-6 s; a rare run hangs, so a timed-out run is tried once more.
    """
    budget = LOAD_TIME + round(1000 * animation_time)
    for _ in range(CHROMIUM_ATTEMPTS):
        profile = tempfile.mkdtemp(prefix="chromium-profile-", dir=png.parent)
        command = [
            CHROMIUM, *CHROMIUM_FLAGS, *flags, f"--user-data-dir={profile}",
            f"--virtual-time-budget={budget}", f"--screenshot={png}", page.resolve().as_uri(),
        ]
        result = run_chromium(command, timeout=CHROMIUM_TIMEOUT)
        if result is not None:
            break
    else:
        pytest.fail(f"chromium timed out {CHROMIUM_ATTEMPTS} times after {CHROMIUM_TIMEOUT} s")
    assert result.returncode == 0, result.stderr[-2000:]
    assert png.is_file(), f"chromium wrote no screenshot:\n{result.stderr[-2000:]}"
    return image.imread(png)[:, :, :3]


def distinct_colours(rgb: np.ndarray) -> int:
    q = np.round(rgb * 31).astype(int)
    return len(np.unique(q[..., 0] * 1024 + q[..., 1] * 32 + q[..., 2]))


def wall_mask(rgb: np.ndarray) -> np.ndarray:
    """Pixels in the wall's beige (RGBA 0.75, 0.7, 0.6, 0.5 over Meshcat's blue-grey sky)."""
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    return (r - b > 0.08) & (g - b > 0.04) & (r - g < 0.12) & (r > 0.4)


def rotor_pixels(rgb: np.ndarray) -> tuple[int, int]:
    """(red, blue) pixel counts: the front rotor pair is red, the other four blue."""
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    red = (r > 0.55) & (g < 0.35) & (b < 0.35)
    blue = (b > 0.5) & (r < 0.35) & (b - g > 0.2)
    return int(red.sum()), int(blue.sum())


def vehicle_span(rgb: np.ndarray) -> int:
    """[px] width of the largest cluster of rotor pixels (red or a blue with little green,
    not the wind arrow's light blue): how wide the vehicle is drawn."""
    from scipy import ndimage

    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    rotors = ((r > 0.55) & (g < 0.35) & (b < 0.35)) | ((b > 0.5) & (r < 0.35) & (g < 0.35))
    arrow = ndimage.binary_dilation((b > 0.75) & (g > 0.4) & (r < 0.35), iterations=ARROW_RIM)
    rotors &= ~arrow  # the wind arrow's shaded rim is as dark a blue as a rotor
    labels, n = ndimage.label(ndimage.binary_dilation(rotors, iterations=VEHICLE_GAP))
    if n == 0:
        return 0
    sizes = ndimage.sum(rotors, labels, range(1, n + 1))
    columns = np.nonzero((labels == 1 + int(np.argmax(sizes))) & rotors)[1]
    return int(columns.max() - columns.min())


def missing_scene(rgb: np.ndarray) -> list[str]:
    """What the screenshot lacks to count as a drawn Meshcat scene; empty when it is drawn."""
    h, w, _ = rgb.shape
    centre_std = float(rgb[h // 4 : 3 * h // 4, w // 4 : 3 * w // 4].std())
    colours = distinct_colours(rgb)
    wall = float(wall_mask(rgb).mean())
    problems = []
    if centre_std < MIN_CENTRE_STD:
        problems.append(f"centre is uniform (std {centre_std:.3f} < {MIN_CENTRE_STD})")
    if colours < MIN_COLOURS:
        problems.append(f"{colours} distinct colours < {MIN_COLOURS}")
    if wall < MIN_WALL_FRACTION:
        problems.append(f"wall colour covers {wall:.3f} < {MIN_WALL_FRACTION} of the image")
    return problems


def run_recording(out_dir: Path, duration: float) -> Path:
    scenario = LoadScenario("wind_45", overrides=[f"{{duration: {duration}}}"])
    record = out_dir / "recording.html"
    Simulate(scenario, out_dir=out_dir, record=record, plots=False)
    return record


@pytest.fixture(scope="module")
def recording(tmp_path_factory) -> Path:
    """A 1 s recording of wind_45 (the hexarotor still on the ground at the origin)."""
    return run_recording(tmp_path_factory.mktemp("recording"), duration=1.0)


def meshcat_commands(html: str) -> list[bytes]:
    """The msgpack commands StaticHtml embeds as base64 data URIs."""
    blobs = re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", html)
    return [base64.b64decode(blob) for blob in blobs]


def test_recording_is_self_contained(recording):
    html = recording.read_text()
    tags = re.findall(r"<(?:script|link|img|iframe)\b[^>]*>", html, flags=re.IGNORECASE)
    assert tags, "no <script> tag: not a Meshcat page"
    remote = [t for t in tags if re.search(r"""(?:src|href)\s*=\s*["']?(?:https?:)?//""", t, re.I)]
    assert remote == [], f"tags load from off the machine: {remote}"
    assert not re.search(r"""<script\b[^>]*\bsrc\s*=""", html, flags=re.IGNORECASE)
    commands = meshcat_commands(html)
    assert any(b"set_animation" in c[:40] for c in commands), "the recording was not published"
    assert any(b"/hexsep/forces/wind" in c for c in commands), "no force arrows in the scene"


@needs_chromium
def test_recording_draws_the_scene(recording, tmp_path):
    rgb = screenshot(recording, tmp_path / "recording.png", animation_time=1.0)
    assert missing_scene(rgb) == []


@pytest.fixture(scope="module")
def hover_recording(tmp_path_factory) -> tuple[Path, dict]:
    """A 10 s recording of wind_45 (the hexarotor hovering 0.2 m from the wall) and its run's
    time series."""
    from hexsep.results import read_series

    out = tmp_path_factory.mktemp("hover_recording")
    record = run_recording(out, duration=10.0)
    return record, read_series(out / "timeseries.csv")


def recorded_camera(html: str) -> tuple[np.ndarray, np.ndarray]:
    """(camera, target) in Drake's z-up W [m], from the recording's camera commands (three.js
    is y-up: its (x, y, z) is Drake's (x, z, -y))."""
    def vector(blob: bytes) -> np.ndarray:  # msgpack: "value": a 3-array of float64
        at = blob.index(b"\xa5value\x93") + 7
        values = [struct.unpack(">d", blob[at + 9 * k + 1: at + 9 * k + 9])[0]
                  for k in range(3) if blob[at + 9 * k] == 0xCB]
        assert len(values) == 3, blob
        x, y, z = values
        return np.array([x, -z, y])

    commands = meshcat_commands(html)
    position = [c for c in commands if b"/Cameras/default/rotated/<object>" in c
                and b"position" in c]
    target = [c for c in commands if b"set_target" in c[:40]]
    assert position and target, "the recording sets no camera"
    return vector(position[-1]), vector(target[-1])


def test_the_recording_opens_framing_the_vehicle_at_the_wall(hover_recording):
    """The camera looks at the hovering vehicle from close by, with the wall behind it in view:
    target within 0.6 m of the body, the body at most 3.5 m from the camera, and the wall's
    point ahead of the body within 25 deg of the view direction."""
    record, series = hover_recording
    camera, target = recorded_camera(record.read_text())
    body = series["p_WB"][-1]
    assert body[1] > 4.0 and abs(body[2] - 1.0) < 0.1  # hovering in front of the wall
    assert np.linalg.norm(target - body) < 0.6, (target, body)
    assert np.linalg.norm(camera - body) < 3.5, (camera, body)
    wall = np.array([body[0], LoadScenario("wind_45").wall.position_y, body[2]])
    view, to_wall = target - camera, wall - camera
    angle = np.degrees(np.arccos(view @ to_wall / np.linalg.norm(view) / np.linalg.norm(to_wall)))
    assert angle < 25.0, angle


@needs_chromium
def test_recording_shows_the_hexarotor_at_the_wall(hover_recording, tmp_path):
    """After 10 s the hexarotor hovers in front of the wall, in the default camera's view,
    drawn large enough to see (MIN_VEHICLE_SPAN of the 800 px width)."""
    record, _ = hover_recording
    rgb = screenshot(record, tmp_path / "recording.png", animation_time=10.0)
    assert missing_scene(rgb) == []
    red, blue = rotor_pixels(rgb)
    assert red >= MIN_ROTOR_PIXELS and blue >= MIN_ROTOR_PIXELS, (red, blue)
    assert vehicle_span(rgb) >= MIN_VEHICLE_SPAN, vehicle_span(rgb)


@needs_chromium
def test_blank_page_is_rejected(tmp_path):
    page = tmp_path / "blank.html"
    page.write_text("<!doctype html><html><body></body></html>\n")
    rgb = screenshot(page, tmp_path / "blank.png")
    assert len(missing_scene(rgb)) == 3
    assert rotor_pixels(rgb) == (0, 0)


@needs_chromium
def test_recording_without_webgl_is_rejected(recording, tmp_path):
    rgb = screenshot(recording, tmp_path / "no_webgl.png", flags=["--disable-webgl"])
    assert len(missing_scene(rgb)) == 3
