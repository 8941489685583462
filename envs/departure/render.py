"""Top-view rendering of ``maxaccel/IntersectionDeparture-v0``: ``rgb_array`` frames and the ``human`` window.

The frame (:func:`render_scene`, numpy) shows the whole simulated major road, x in :data:`X_RANGE_M` (150 m
either side of the junction: 10.8 s of approach at the default 13.9 m/s traffic speed, more than the 6.5-7.1 s
HCM critical gaps of a car and the 11.5 s design gap of a combination truck), and y in :data:`Y_RANGE_M` (the
minor approach 45 m back, the north leg 15 m), at :data:`PX_PER_M`: 1050 x 210 px. The approach and the junction
are tinted with :func:`envs.grade.grade_colour` (red uphill, blue downhill for the ego). Vehicles have the colours
of every maxaccel env (:mod:`envs.bounded_vehicle`): priority vehicles their category's
(:data:`~envs.bounded_vehicle.CATEGORY_COLOURS`: V1 light blue, V2 violet, V3 orange), the ego green
(:data:`~envs.bounded_vehicle.EGO_COLOUR`), queue vehicles yellow (:data:`QUEUE_COLOUR`, as in
``maxaccel/HighwayDeparture-v0``). The minor stop line is white, or red/green with the signal. With ``occlusion``
the two corner buildings are dark brown, and the priority vehicles the ego's driver does not see are drawn dimmer
when the caller passes the visibility. A legend at the top left (:func:`envs.highway_render.draw_legend`, drawn with
pygame) names the ego's category, load, the episode's grade and limits, and the colours.

``render_mode="human"`` shows the frames in a pygame window (:class:`Viewer`), as highway-env's renderer does;
under ``SDL_VIDEODRIVER=dummy`` it runs headless.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from envs.bounded_vehicle import CATEGORY_COLOURS, EGO_COLOUR
from envs.departure.road import LANE_WIDTH_M, MAJOR_HALF_LENGTH_M, STOP_LINE_Y_M, Box, Occlusion
from envs.departure.traffic import CATEGORY_NAMES, LaneTraffic, RouteVehicle
from envs.grade import grade_colour
from envs.highway_render import draw_legend

#: the view [m]: the whole simulated major road, the minor approach 45 m back and the north leg 15 m (module
#: docstring) — design choice
X_RANGE_M = (-MAJOR_HALF_LENGTH_M, MAJOR_HALF_LENGTH_M)
Y_RANGE_M = (-45.0, 15.0)
#: scale [px/m]: a car (4 m) is 14 px long, the frame 1050 x 210 px — design choice
PX_PER_M = 3.5
#: render colour of the queue vehicles [RGB]: a yellow, apart from the ego's green and the categories' colours —
#: design choice (``maxaccel/HighwayDeparture-v0``'s ``QUEUE_COLOUR``)
QUEUE_COLOUR = (230, 200, 40)
#: colours of the ground, the roads and the corner buildings [RGB] — design choice
GRASS, ROAD, BUILDING = (90, 150, 90), (100, 100, 100), (110, 80, 60)


def _to_px(x: NDArray[np.float64], y: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    return (x - X_RANGE_M[0]) * PX_PER_M, (Y_RANGE_M[1] - y) * PX_PER_M


def _fill_box(img: NDArray[np.uint8], box: Box, colour: tuple[int, ...]) -> None:
    cx, cy, c, s, length, width = box
    h, w = img.shape[:2]
    r = 0.5 * (length + width)
    px0, py1 = _to_px(np.array(cx - r), np.array(cy - r))
    px1, py0 = _to_px(np.array(cx + r), np.array(cy + r))
    i0, i1 = max(0, int(py0)), min(h, int(py1) + 1)
    j0, j1 = max(0, int(px0)), min(w, int(px1) + 1)
    if i0 >= i1 or j0 >= j1:
        return
    jj, ii = np.meshgrid(np.arange(j0, j1) + 0.5, np.arange(i0, i1) + 0.5)
    x = jj / PX_PER_M + X_RANGE_M[0] - cx
    y = Y_RANGE_M[1] - ii / PX_PER_M - cy
    mask = (np.abs(x * c + y * s) <= 0.5 * length) & (np.abs(-x * s + y * c) <= 0.5 * width)
    img[i0:i1, j0:j1][mask] = colour


def _buildings(img: NDArray[np.uint8], occlusion: Occlusion) -> None:
    """The two corner buildings of ``occlusion``, clipped to the image."""
    depth = Y_RANGE_M[1] - Y_RANGE_M[0]
    width = X_RANGE_M[1] - X_RANGE_M[0]
    cy = occlusion.corner_y_m - 0.5 * depth
    for side in (1.0, -1.0):
        _fill_box(img, (side * (occlusion.corner_lateral_m + 0.5 * width), cy, 1.0, 0.0, width, depth), BUILDING)


def render_scene(ego: RouteVehicle, queue: Sequence[RouteVehicle], lanes: Sequence[LaneTraffic],
                 signal_state: str | None, occlusion: Occlusion | None = None,
                 visible: Sequence[NDArray[np.bool_]] | None = None, legend: str | None = None) -> NDArray[np.uint8]:
    """An RGB image (H, W, 3) of the scene. ``signal_state``: None (stop sign), "red" or "green";
    ``occlusion``: the corner buildings to draw; ``visible``: per lane, the vehicles the ego's driver sees;
    ``legend``: the ego's text of the legend (None: no legend)."""
    w = int((X_RANGE_M[1] - X_RANGE_M[0]) * PX_PER_M)
    h = int((Y_RANGE_M[1] - Y_RANGE_M[0]) * PX_PER_M)
    img = np.full((h, w, 3), GRASS, dtype=np.uint8)
    big = 1e3
    _fill_box(img, (0.0, 0.0, 1.0, 0.0, big, 2 * LANE_WIDTH_M), ROAD)  # major road
    minor = tuple(int(0.5 * (a + b)) for a, b in zip(grade_colour(ego.grade(-20.0)), ROAD, strict=True))
    _fill_box(img, (0.0, -0.5 * big - LANE_WIDTH_M, 0.0, 1.0, big, 2 * LANE_WIDTH_M), minor)
    _fill_box(img, (0.0, 0.5 * big + LANE_WIDTH_M, 0.0, 1.0, big, 2 * LANE_WIDTH_M), ROAD)
    line = {None: (255, 255, 255), "red": (230, 30, 30), "green": (30, 230, 30)}[signal_state]
    _fill_box(img, (0.5 * LANE_WIDTH_M, STOP_LINE_Y_M, 1.0, 0.0, LANE_WIDTH_M, 0.4), line)
    if occlusion is not None:
        _buildings(img, occlusion)
    for k, lane in enumerate(lanes):
        for i in range(lane.n):
            seen = visible is None or bool(visible[k][i])
            shade = CATEGORY_COLOURS[CATEGORY_NAMES[int(lane.cat[i])]]
            _fill_box(img, lane.box(i), shade if seen else tuple(c // 2 + 40 for c in shade))
    for qv in queue:
        _fill_box(img, qv.box(), QUEUE_COLOUR)
    _fill_box(img, ego.box(), EGO_COLOUR)
    return img if legend is None else with_legend(img, legend)


def with_legend(img: NDArray[np.uint8], ego_text: str) -> NDArray[np.uint8]:
    """``img`` with the legend of every maxaccel env drawn at its top left: the ego's swatch with ``ego_text``, the
    queue's and each category's (pygame, imported here only)."""
    import pygame

    surface = pygame.surfarray.make_surface(np.ascontiguousarray(img.swapaxes(0, 1)))
    draw_legend(surface, ego_text, True, extra=((QUEUE_COLOUR, "queue"),))
    return np.ascontiguousarray(pygame.surfarray.array3d(surface).swapaxes(0, 1))


class Viewer:
    """A pygame window showing the frames of ``render_mode="human"`` (highway-env's ``EnvViewer`` does the same for
    its envs); closing the window ends nothing but the window."""

    def __init__(self, title: str) -> None:
        import pygame

        pygame.display.init()
        self._pygame: Any = pygame
        self._title = title
        self._screen: Any = None

    def show(self, frame: NDArray[np.uint8]) -> None:
        """Display ``frame`` (H, W, 3) and handle the window's events."""
        pygame = self._pygame
        if self._screen is None or self._screen.get_size() != (frame.shape[1], frame.shape[0]):
            self._screen = pygame.display.set_mode((frame.shape[1], frame.shape[0]))
            pygame.display.set_caption(self._title)
        pygame.surfarray.blit_array(self._screen, frame.swapaxes(0, 1))
        pygame.display.flip()
        for event in pygame.event.get():
            if event.type == pygame.QUIT:
                self.close()
                return

    def close(self) -> None:
        """Close the window (pygame's display)."""
        if self._screen is not None:
            self._pygame.display.quit()
            self._screen = None
