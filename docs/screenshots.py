"""Draw the pictures of the documentation again from a run of the demo.

    python docs/screenshots.py [RUN_DIR]      # default: runs the demo into runs/demo

Writes into docs/img/:

- ``demo_map.png``: the run's map.png;
- ``old_town_network.png``: `cosim network info networks/old_town/old_town.net.xml --map`;
- ``report_headline.png`` and ``report_incidents.png``: the top of the run's report.html
  and its incident list, as headless Chromium shows them (needs Debian's chromium);
- ``replay_frame.png``: a frame of `cosim replay` at the demo's first conflict;
- ``live_view.png``: sumo-gui's live view 235 s into the demo, cc0 in the pedestrian zone
  (needs a display, or Debian's xvfb: the script runs it under ``xvfb-run`` when there is
  none).

Each picture is written whole or not at all; a missing tool skips its pictures, saying so.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
IMG = ROOT / "docs" / "img"
DEMO = ROOT / "scenarios" / "demo.yaml"


def main(argv: list[str]) -> int:
    with tempfile.TemporaryDirectory(prefix="cosim-shots-") as scratch:
        work = Path(scratch)
        run = Path(argv[0]) if argv else Path("runs") / "demo"  # (the report shows it)
        if not argv:
            _cosim("run", "scenarios/demo.yaml", "--out", str(run), "--quiet")
        _cosim("report", str(run))
        run = run if run.is_absolute() else ROOT / run
        _save(run / "map.png", IMG / "demo_map.png")
        _cosim("network", "info", "networks/old_town/old_town.net.xml", "--map",
               str(work / "network.png"))
        _save(work / "network.png", IMG / "old_town_network.png")
        chromium = shutil.which("chromium")
        if chromium is None:
            print("no chromium: the report's pictures are left as they are")
        else:
            _page_shot(chromium, run / "report.html", "", (1400, 1150),
                       IMG / "report_headline.png", work)
            _page_shot(chromium, _section(run / "report.html", "Incidents", work), "",
                       (1400, 1000), IMG / "report_incidents.png", work)
        _replay_frame(run, IMG / "replay_frame.png", work)
        _live_view(IMG / "live_view.png", work)
    return 0


def _cosim(*args: str, env: dict[str, str] | None = None) -> None:
    subprocess.run([sys.executable, "-m", "cosim", *args], check=True, cwd=ROOT, env=env)


def _save(source: Path, target: Path) -> None:
    """`source` as a PNG at `target`, reduced to a palette (smaller files), renamed over
    the old one once written."""
    from PIL import Image

    tmp = target.with_name(f".{target.name}.tmp")
    with Image.open(source) as picture:
        picture.convert("RGB").quantize(colors=128).save(tmp, format="PNG", optimize=True)
    os.replace(tmp, target)
    print(f"{target.relative_to(ROOT)}")


def _page_shot(chromium: str, page: Path, fragment: str, size: tuple[int, int],
               target: Path, work: Path) -> None:
    shot = work / f"{target.stem}-raw.png"
    subprocess.run([chromium, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
                    "--disable-background-networking", "--disable-component-update",
                    "--disable-sync", f"--user-data-dir={work / 'profile'}",
                    "--virtual-time-budget=10000", f"--window-size={size[0]},{size[1]}",
                    f"--screenshot={shot}", page.as_uri() + fragment],
                   check=True, capture_output=True, timeout=180)
    _save(shot, target)


def _section(page: Path, title: str, work: Path) -> Path:
    """A page of the report's section `title` alone (headless Chromium's screenshot is of
    the top of a page)."""
    text = page.read_text(encoding="utf-8")
    head = text[:text.index("<body>") + len("<body>")]
    start = text.index(f"<h2>{title}</h2>")
    end = text.index("<h2>", start + 4)
    out = work / f"{title.lower()}.html"
    out.write_text(head + text[start:end] + "</body></html>\n", encoding="utf-8")
    return out


def _replay_frame(run: Path, target: Path, work: Path) -> None:
    from PIL import Image

    conflicts = [json.loads(line) for line in
                 (run / "conflicts.jsonl").read_text().splitlines() if line.strip()]
    at = conflicts[0] if conflicts else {"t": 120.0, "cybercar": "cc0"}
    gif = work / "frame.gif"
    t = float(at.get("t_min_ttc_s", at["t"]))
    _cosim("replay", str(run), "--out", str(gif), "--cybercar", str(at["cybercar"]),
           "--start", f"{t:.1f}", "--end", f"{t + 0.1:.1f}", "--view", "40")
    with Image.open(gif) as frames:
        frames.seek(0)
        frames.convert("RGB").save(work / "frame.png")
    _save(work / "frame.png", target)


def _live_view(target: Path, work: Path) -> None:
    shot = work / "live.png"
    args = ["run", str(DEMO), "--out", str(work / "live"), "--quiet", "--gui",
            "--duration", "235", "--window", "1100x750", "--screenshot", str(shot)]
    if os.environ.get("DISPLAY"):
        _cosim(*args)
    elif shutil.which("xvfb-run"):
        subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 1400x1000x24", sys.executable,
                        "-m", "cosim", *args], check=True, cwd=ROOT)
    else:
        print("no display and no xvfb-run: the live view's picture is left as it is")
        return
    _save(shot, target)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
