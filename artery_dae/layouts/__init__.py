"""The grid layouts of the semi-discrete model (``docs/layouts.md``), and their registry.

``"staggered"`` (the default): the velocity at the midpoints and T2 at the
nodes; every mode the grid carries is damped like the continuum's.
``"paper"``: the paper's layout, u at the nodes; it has almost undamped
two-cell modes that hold IDA's step near 5e-5.

:data:`LAYOUTS` is the one registry of layouts (the names
``GridParameters(layout=...)`` accepts); :func:`register_layout` adds one
(a study variant of ``validation/``, say), and each name goes into
:data:`artery_dae.params.LAYOUT_NAMES`, the names the parameters check against.
This package imports nothing that imports it back: the grid, the parameters,
the model base class and the wall laws.
"""

from __future__ import annotations

from ..grid import Layout
from ..model import SemiDiscreteDAE
from ..model_inputs import ModelEnds, ModelGrid, ModelPhysics
from ..params import LAYOUT_NAMES
from .paper import PaperDAE, PaperLayout
from .staggered import StaggeredDAE, StaggeredLayout
from .staggered4 import Staggered4DAE
from .staggered_tube import StaggeredTubeDAE

#: name -> (index layout class, model class); the default first.
LAYOUTS: dict[str, tuple[type[Layout], type[SemiDiscreteDAE]]] = {
    "staggered": (StaggeredLayout, StaggeredDAE),
    "paper": (PaperLayout, PaperDAE),
    "staggered4": (Staggered4DAE.layout_class, Staggered4DAE),
}
LAYOUT_NAMES.extend(LAYOUTS)  # the names the parameters accept

#: (layout, wall family) -> model class of a family other than the membrane (whose
#: model is the layout's own, :data:`LAYOUTS`): the family's unknowns, equations and
#: end rows on that layout (``docs/model.md``, "Wall families").
FAMILY_MODELS: dict[tuple[str, str], type[SemiDiscreteDAE]] = {
    ("staggered", "tube"): StaggeredTubeDAE,
}


def register_layout(name: str, model_class: type[SemiDiscreteDAE]) -> None:
    """Add a layout under ``name`` (its index layout is ``model_class.layout_class``).

    Raises
    ------
    ValueError
        ``name`` is taken, or ``model_class`` is not a SemiDiscreteDAE subclass.
    """
    if not (isinstance(model_class, type) and issubclass(model_class, SemiDiscreteDAE)):
        raise ValueError(f"model_class = {model_class!r:.80} is not a SemiDiscreteDAE "
                         "subclass; admissible: a subclass of artery_dae.model.SemiDiscreteDAE")
    if name in LAYOUTS:
        raise ValueError(f"name = {name!r} is taken; admissible: a name not in "
                         f"{', '.join(LAYOUTS)}")
    LAYOUTS[name] = (model_class.layout_class, model_class)
    LAYOUT_NAMES.append(name)


def make_layout(name: str, n: int, L: float) -> Layout:
    """The index layout called ``name`` on n cells of a tube of length L (no end unknowns)."""
    return LAYOUTS[name][0](n, L)


def model_class(layout: str, family: str) -> type[SemiDiscreteDAE]:
    """The model class of wall family ``family`` on ``layout``.

    Raises
    ------
    ValueError
        The layout does not take the family, naming the layouts that do.
    """
    if family == "membrane":
        return LAYOUTS[layout][1]
    if (layout, family) not in FAMILY_MODELS:
        takes = [name for name, fam in FAMILY_MODELS if fam == family]
        raise ValueError(f"layout = {layout!r} does not take a wall of the {family} family; "
                         f"admissible: layout = {' or '.join(map(repr, takes)) or 'none'}")
    return FAMILY_MODELS[(layout, family)]


def make_model(physics: ModelPhysics, grid: ModelGrid, ends: ModelEnds) -> SemiDiscreteDAE:
    """The semi-discrete model in the layout that ``grid.layout`` names, with ``ends``, for
    the wall family of ``physics.wall_law``."""
    return model_class(grid.layout, physics.wall_law.family)(physics, grid, ends)


__all__ = ["FAMILY_MODELS", "LAYOUTS", "PaperDAE", "PaperLayout", "StaggeredDAE",
           "StaggeredLayout", "make_layout", "make_model", "model_class", "register_layout"]
