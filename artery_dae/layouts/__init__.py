"""The two grid layouts of the semi-discrete model (``docs/layouts.md``).

``"staggered"`` (the default): the velocity at the midpoints and T2 at the
nodes; every mode the grid carries is damped like the continuum's.
``"paper"``: the paper's layout, u at the nodes; it has almost undamped
two-cell modes that hold IDA's step near 5e-5.
"""

from __future__ import annotations

from .paper import PaperDAE, PaperLayout
from .staggered import StaggeredDAE, StaggeredLayout

#: name -> (index layout, model class)
LAYOUT_CLASSES = {
    "staggered": (StaggeredLayout, StaggeredDAE),
    "paper": (PaperLayout, PaperDAE),
}
LAYOUTS = tuple(LAYOUT_CLASSES)

__all__ = ["LAYOUTS", "LAYOUT_CLASSES", "PaperDAE", "PaperLayout", "StaggeredDAE",
           "StaggeredLayout"]
