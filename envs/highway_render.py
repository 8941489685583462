"""Rendering additions of the highway-env family: the legend of vehicle colours.

Drawn on highway-env's ``WorldSurface`` after its own drawing (:meth:`envs.limits_env.MaxAccelEnvMixin.render`).
pygame is imported inside the function only, as highway-env's renderer does at render time.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from envs.bounded_vehicle import CATEGORY_COLOURS, EGO_COLOUR

#: legend placement and size [px]: below the grade annotation of :func:`envs.grade.draw_grade_overlay` (a
#: 18 px font at y = 5); design choice
LEGEND_TOP_PX = 22
LEGEND_FONT_PX = 18
SWATCH_PX = 10
TEXT_COLOUR = (10, 10, 10)
BACKGROUND = (255, 255, 255)


def draw_legend(surface: Any, ego_text: str, categories: bool,
                extra: Sequence[tuple[tuple[int, int, int], str]] = ()) -> None:
    """One line at the top left: the ego's swatch with ``ego_text``, the ``extra`` (colour, text) swatches and, if
    ``categories`` (the traffic has realistic limits, so its vehicles carry their category's colour), a swatch per
    category."""
    import pygame

    if not pygame.font.get_init():
        pygame.font.init()
    font = pygame.font.Font(None, LEGEND_FONT_PX)
    entries = [(EGO_COLOUR, ego_text), *extra]
    if categories:
        entries += list((colour, name) for name, colour in CATEGORY_COLOURS.items())
    x = 5
    for colour, text in entries:
        label = font.render(text, True, TEXT_COLOUR, BACKGROUND)
        height = label.get_height()
        pygame.draw.rect(surface, BACKGROUND, (x, LEGEND_TOP_PX, SWATCH_PX + 4 + label.get_width(), height))
        pygame.draw.rect(surface, colour, (x, LEGEND_TOP_PX + (height - SWATCH_PX) // 2, SWATCH_PX, SWATCH_PX))
        surface.blit(label, (x + SWATCH_PX + 4, LEGEND_TOP_PX))
        x += SWATCH_PX + 4 + label.get_width() + 8
