# SPDX-License-Identifier: BSD-3-Clause
"""docs/workcell.png: the workcell's run with the avoidance on beside the one with it off.

    .venv/bin/python docs/workcell_picture.py ON.lcmlog OFF.lcmlog docs/workcell.png

ON and OFF are LCM logs of config/iiwa_workcell.yaml (tools/launch ... --lockstep --log FILE;
OFF: tools/demo's variant, arm avoidance and the flange's fields off). Each is drawn with
`tools/plot log`; the picture keeps its top (x-y) and side (x-z) views of the flange's path
and the obstacles, on at the left, off at the right, and one legend, in 128 colours.
"""

import subprocess
import sys
import tempfile
from pathlib import Path

from PIL import Image, ImageDraw, ImageFont

ROOT = Path(__file__).resolve().parents[1]
# In tools/plot log's 1300 x 2300 figure: the top and side views, and the legend below them.
VIEWS = (0, 1840, 660, 2160)
LEGEND = (240, 2225, 1060, 2300)


def plot(log: str, folder: Path, name: str) -> Image.Image:
    png = folder / f"{name}.png"
    subprocess.run(
        [str(ROOT / "tools/plot"), "log", log, "--out", str(png)],
        check=True,
        stdout=subprocess.DEVNULL,
    )
    image = Image.open(png).convert("RGB")
    if image.size != (1300, 2300):
        sys.exit(f"workcell_picture: {png} is {image.size}, expected tools/plot's 1300 x 2300")
    return image


def main() -> int:
    if len(sys.argv) != 4:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    on_log, off_log, out = sys.argv[1:]
    with tempfile.TemporaryDirectory() as folder:
        on = plot(on_log, Path(folder), "on")
        off = plot(off_log, Path(folder), "off")
    width = VIEWS[2] - VIEWS[0]
    height = VIEWS[3] - VIEWS[1]
    legend = on.crop(LEGEND)
    picture = Image.new("RGB", (2 * width, 40 + height + legend.size[1]), "white")
    picture.paste(on.crop(VIEWS), (0, 40))
    picture.paste(off.crop(VIEWS), (width, 40))
    picture.paste(legend, ((2 * width - legend.size[0]) // 2, 40 + height))
    draw = ImageDraw.Draw(picture)
    font = ImageFont.load_default(size=22)
    draw.text((20, 8), "arm avoidance and flange fields on", fill="black", font=font)
    draw.text((width + 20, 8), "both off", fill="black", font=font)
    picture.quantize(colors=128).save(out, optimize=True)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
