"""The paper's figures of Section 5: what each one needs and how it is drawn.

:data:`FIGURES` lists them in the paper's order; each :class:`FigureSpec` builds its
figure (:mod:`serpentail.plotting`) and the rows of its CSV
(:mod:`serpentail.reproduce.csvs`) from the sweeps of the studies it needs.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

from ..plotting import figure_configurations, figure_family, figure_tension
from .csvs import configuration_rows, tension_rows

__all__ = ["FIGURES", "FigureSpec"]


@dataclass(frozen=True)
class FigureSpec:
    """One figure of the paper: its file stem, the studies it needs, how to draw it.

    ``build(exact, paper)`` returns the figure and the rows of its CSV; ``needs`` lists
    the studies of which at least one must have been run (all, when ``need_all``).
    """

    stem: str
    number: int
    caption: str
    needs: tuple[str, ...]
    build: Callable[[Mapping, Mapping], tuple]
    need_all: bool = True

    def available(self, exact: Mapping) -> bool:
        """Whether the studies run (the keys of ``exact``) are enough to draw the figure."""
        present = [n in exact for n in self.needs]
        return all(present) if self.need_all else any(present)


def _configurations(study: str, caption: str):
    def build(exact, paper):
        fig = figure_configurations(exact[study], caption)
        return fig, configuration_rows(study, exact[study])

    return build


def _tensions(study: str, cables: tuple[str, ...], caption: str):
    def build(exact, paper):
        fig = figure_tension(exact[study], paper.get(study), cables=cables, title=caption)
        return fig, tension_rows(exact[study], paper.get(study), cables)

    return build


def _family(studies: tuple[str, ...], titles: tuple[str, ...], caption: str):
    def build(exact, paper):
        present = [(n, t) for n, t in zip(studies, titles, strict=True) if n in exact]
        fig = figure_family(
            [exact[n] for n, _ in present], [t for _, t in present], suptitle=caption
        )
        rows = [row for n, _ in present for row in configuration_rows(n, exact[n])]
        return fig, rows

    return build


_CAPTIONS = {
    3: "Fig. 3: parallel bending, kinematic (dashed) and static (solid) configurations",
    4: "Fig. 4: cable 1-1 tension for parallel bending",
    5: "Fig. 5: antagonistic bending, kinematic (dashed) and static (solid) configurations",
    6: "Fig. 6: segment-2 cable tensions for antagonistic bending",
    7: "Fig. 7: zero-displacement configurations for varied spring stiffness",
    8: "Fig. 8: zero-displacement configurations for added mass",
}

#: The paper's figures of Section 5, in order.
FIGURES: tuple[FigureSpec, ...] = (
    FigureSpec(
        "fig3_parallel_configurations",
        3,
        _CAPTIONS[3],
        ("parallel",),
        _configurations("parallel", _CAPTIONS[3]),
    ),
    FigureSpec(
        "fig4_parallel_tension_1-1",
        4,
        _CAPTIONS[4],
        ("parallel",),
        _tensions("parallel", ("1-1",), _CAPTIONS[4]),
    ),
    FigureSpec(
        "fig5_antagonistic_configurations",
        5,
        _CAPTIONS[5],
        ("antagonistic",),
        _configurations("antagonistic", _CAPTIONS[5]),
    ),
    FigureSpec(
        "fig6_antagonistic_segment2_tensions",
        6,
        _CAPTIONS[6],
        ("antagonistic",),
        _tensions("antagonistic", ("2-1", "2-2", "2-3"), _CAPTIONS[6]),
    ),
    FigureSpec(
        "fig7_stiffness",
        7,
        _CAPTIONS[7],
        ("stiffness-1", "stiffness-2"),
        _family(
            ("stiffness-1", "stiffness-2"),
            ("(a) segment-1 springs, 4500-16500 N/m", "(b) segment-2 springs, 1000-7000 N/m"),
            _CAPTIONS[7],
        ),
        need_all=False,
    ),
    FigureSpec(
        "fig8_mass",
        8,
        _CAPTIONS[8],
        ("mass-distributed", "mass-tip"),
        _family(
            ("mass-distributed", "mass-tip"),
            ("(a) 0-20 g added to every disk", "(b) 0-100 g added at the tip"),
            _CAPTIONS[8],
        ),
        need_all=False,
    ),
)
