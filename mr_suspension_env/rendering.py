"""A drawing of the quarter car (PIL, ~1 ms a frame): body, wheel, spring, damper coloured by voltage,
tire, road, and the current values."""

from __future__ import annotations

import numpy as np
from PIL import Image, ImageDraw

from . import kernel
from .quarter_car import QuarterCar

_K = kernel.OUTPUT_INDEX
WIDTH, HEIGHT = 480, 400
PX_PER_M = 600.0  # displacements are drawn 600 px per metre, so centimetres are visible


def _zigzag(x: float, y_top: float, y_bottom: float, turns: int = 6, half_width: float = 14.0) -> list[tuple]:
    ys = np.linspace(y_top, y_bottom, 2 * turns + 3)
    xs = [x] + [x + (half_width if k % 2 else -half_width) for k in range(2 * turns + 1)] + [x]
    return list(zip(xs, ys, strict=True))


def voltage_colour(fraction: float) -> tuple[int, int, int]:
    """Blue at 0 V to red at v_max."""
    f = min(max(fraction, 0.0), 1.0)
    return int(40 + 200 * f), 60, int(220 - 180 * f)


class CarRenderer:
    def __init__(self, car: QuarterCar, mode: str) -> None:
        self.car = car
        self.mode = mode
        self._figure = None

    def draw(self, record: np.ndarray, x_road: float, voltage: float, time: float) -> np.ndarray | None:
        img = Image.new("RGB", (WIDTH, HEIGHT), (245, 245, 240))
        d = ImageDraw.Draw(img)
        xb, xw = float(record[_K["x_body"]]), float(record[_K["x_wheel"]])
        road_y = 330 - PX_PER_M * x_road
        wheel_y = 270 - PX_PER_M * xw
        body_y = 120 - PX_PER_M * xb
        cx = 200
        d.rectangle([0, road_y, WIDTH, HEIGHT], fill=(120, 110, 100))  # road
        d.line(_zigzag(cx, wheel_y + 22, road_y, turns=3, half_width=8), fill=(30, 30, 30), width=2)  # tire
        d.ellipse([cx - 26, wheel_y - 26, cx + 26, wheel_y + 26], fill=(40, 40, 40))  # wheel
        d.line(_zigzag(cx - 35, body_y + 30, wheel_y - 10), fill=(20, 90, 20), width=3)  # spring
        frac = voltage / self.car.v_max if self.car.damper == "mr" and self.car.v_max > 0 else 0.0
        colour = voltage_colour(frac) if self.car.damper == "mr" else (110, 110, 110)
        mid = 0.5 * (body_y + 30 + wheel_y - 10)
        d.line([(cx + 35, body_y + 30), (cx + 35, mid)], fill=(60, 60, 60), width=4)  # damper rod
        d.rectangle([cx + 25, mid - 10, cx + 45, wheel_y - 10], fill=colour)  # damper body
        d.rectangle([cx - 90, body_y - 30, cx + 90, body_y + 30], fill=(70, 110, 170))  # body
        lines = [
            f"t = {time:6.2f} s",
            f"command = {voltage:4.2f} V" if self.car.damper == "mr" else "passive damper",
            f"a_B = {record[_K['a_body']]:+7.2f} m/s^2",
            f"SWS = {1e3 * record[_K['sws']]:+7.1f} mm",
            f"DTL = {record[_K['dtl']]:+7.0f} N",
            f"f_d = {record[_K['damper_force']]:+7.0f} N",
        ]
        for k, text in enumerate(lines):
            d.text((WIDTH - 165, 12 + 16 * k), text, fill=(0, 0, 0))
        frame = np.asarray(img)
        if self.mode == "rgb_array":
            return frame
        self._show(frame)
        return None

    def _show(self, frame: np.ndarray) -> None:
        import matplotlib.pyplot as plt

        if self._figure is None:
            plt.ion()
            self._figure = plt.figure("MRQuarterCar-v0")
            self._image = plt.imshow(frame)
            plt.axis("off")
        else:
            self._image.set_data(frame)
        self._figure.canvas.draw_idle()
        plt.pause(0.001)

    def close(self) -> None:
        if self._figure is not None:
            import matplotlib.pyplot as plt

            plt.close(self._figure)
            self._figure = None
