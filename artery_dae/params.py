"""Physical and grid parameters of the artery model, validated on construction.

All quantities are nondimensional, as in the paper (Pontrelli, *Nonlinear
problems in arterial flows*, sections 2-4).  Defaults are the paper's where it
states them; ``R_u = 1`` and ``L_u = L`` (no pre-stretch) are our choice.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields
from typing import Any

from . import geometry_taper  # noqa: F401  (registers the geometry "taper")
from .checks import (  # noqa: F401  (re-exported: imported from here by the whole package)
    check_bool,
    check_finite,
    check_instance,
    check_int,
    check_range,
    shown,
)
from .declare import insert_fields
from .geometry import Geometry, geometry_of, geometry_parameters
from .walls import (  # noqa: F401  (C_ADMISSIBLE_*, GAMMA_MIN_POSITIVE: re-exported)
    C_ADMISSIBLE_MAX,
    C_ADMISSIBLE_MIN,
    GAMMA_MIN_POSITIVE,
    WallLaw,
    make_wall,
    wall_parameters,
)

#: Largest number of cells: beyond it memory, not the model, is the limit.
N_MAX = 1_000_000

#: The names ``GridParameters(layout=...)`` accepts, the default first. A registry that
#: :mod:`artery_dae.layouts` fills (its layouts, and each ``register_layout``), so that the
#: parameters at the bottom of the import graph know nothing of the layouts' models.
LAYOUT_NAMES: list[str] = []


def declared_fields() -> dict[str, tuple[str, Any]]:
    """The fields of the wall laws' and the geometries' declarations (default None: the
    class writes the membrane's constants itself, with their defaults)."""
    declared = {**wall_parameters(), **geometry_parameters()}
    return {name: (f"{p.kind.__name__} | None", None) for name, p in declared.items()}


@dataclass(frozen=True)
@insert_fields("wall", declared_fields())
class PhysicalParameters:
    """The physics of the tube, the wall and the fluid (nondimensional).

    Parameters
    ----------
    c : float
        Wall material parameter of the strain energy w = c (e^Q - 1) (section 2).
        The paper calls 5 <= c <= 1000 physically admissible; c outside that
        range is refused unless ``allow_inadmissible_c`` is set.
    gamma : float
        Wall viscosity coefficient of eq. (2.3): 0 (purely elastic wall, S
        algebraic) or at least :data:`GAMMA_MIN_POSITIVE`.
    p_ref : float
        Reference transmural pressure at both ends, eq. (3.6). Paper: 10. > 0 with a
        membrane law, >= 0 with a tube law (its pressure at R = R_u;
        ``WallLaw.P_REF_POSITIVE``).
    c1, c3 : float
        Constants of the exponent Q (section 2). Paper: 11.82 and 1.18.
    L : float
        Tube length. Paper: 2.
    R_u : float
        Undeformed radius. The clamped ends are held at R(0) = R(L) = 1
        whatever R_u is (as in the paper), so R_u = 1 means no
        circumferential pre-stretch at the ends and R_u != 1 a pre-stretch
        lambda2 = 1 / R_u there.
    L_u : float or None
        Undeformed membrane length, S(L) = L_u. ``None`` means L_u = L.
    Re : float or None
        Reynolds number of the friction terms (3.2), (3.3); ``None`` is the
        inviscid fluid used in all runs of the paper (f = 0, tau = 0).
    allow_inadmissible_c : bool
        Accept any c > 0 outside the paper's admissible range [5, 1000].
    wall : str
        The wall law, a key of :data:`artery_dae.walls.WALL_LAWS`: "exponential"
        (the paper's, section 2; default). c, gamma, c1 and c3 are its
        parameters; :attr:`wall_law` is the law object, which validates them.
    zeta : float
        Exponent of the velocity profile of the friction f = -2 (zeta + 2) u / (Re R^2)
        and of the wall shear tau = -(zeta + 2) u / (Re R); zeta = 2 (Poiseuille) is the
        paper's (3.2), (3.3). > 0.
    (declared fields) : float, tuple or None
        The constants the wall laws declare beyond c, gamma, c1, c3 and the fields of the
        geometries (:func:`declared_fields`), None when not set; :attr:`geometry` is the
        undeformed tube they describe (:mod:`artery_dae.geometry`).
    """

    c: float = 50.0
    gamma: float = 2.0
    p_ref: float = 10.0
    c1: float = 11.82
    c3: float = 1.18
    L: float = 2.0
    R_u: float = 1.0
    L_u: float | None = None
    Re: float | None = None
    allow_inadmissible_c: bool = field(default=False, compare=False)
    wall: str = "exponential"
    zeta: float = 2.0

    def __post_init__(self) -> None:
        check_bool("allow_inadmissible_c", self.allow_inadmissible_c)
        # The law validates its own parameters (c, gamma, c1, c3) and the name.
        law = make_wall(self)
        object.__setattr__(self, "_wall_law", law)
        L = check_range("L", self.L, 0.0, low_open=True)
        R_u = check_range("R_u", self.R_u, 0.0, low_open=True)
        geometry = geometry_of(lambda name: getattr(self, name), L, R_u)
        object.__setattr__(self, "_geometry", geometry)
        for name, p in geometry_parameters().items():
            if getattr(self, name) is not None:
                object.__setattr__(self, name, p.check(getattr(self, name)))
        # The law's declared constants as the law validated them (another law's keep
        # their values: RunSpec refuses them away from their defaults).
        values = {p.name: getattr(law, p.argument) for p in law.PARAMETERS}
        values.update({
            # A membrane needs p_ref > 0 (its inflation at the ends); a tube law, >= 0.
            "p_ref": check_range("p_ref", self.p_ref, 0.0, low_open=law.P_REF_POSITIVE),
            "L": L,
            "R_u": R_u,
            "zeta": check_range("zeta", self.zeta, 0.0, low_open=True),
        })
        L_u = geometry.meridian_length() if self.L_u is None else self.L_u
        values["L_u"] = check_range("L_u", L_u, 0.0, low_open=True)
        if self.Re is not None:
            values["Re"] = check_range("Re", self.Re, 0.0, low_open=True)
        for key, value in values.items():
            object.__setattr__(self, key, value)

    @property
    def wall_law(self) -> WallLaw:
        """The wall law object (elastic tensions (2.2), viscous part of (2.3)), built once."""
        return self._wall_law

    @property
    def geometry(self) -> Geometry:
        """The undeformed tube: R_u(x), the clamp radii (:mod:`artery_dae.geometry`)."""
        return self._geometry

    @property
    def viscous(self) -> bool:
        """True when the fluid friction terms (3.2), (3.3) are on."""
        return self.Re is not None

    def replace(self, **changes: Any) -> PhysicalParameters:
        """A copy with some fields changed (validated again)."""
        data = {f.name: getattr(self, f.name) for f in fields(self)}
        data.update(changes)
        return PhysicalParameters(**data)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass(frozen=True)
class GridParameters:
    """The grid: n cells of width dx = L / n (section 4), and the layout of the unknowns.

    Parameters
    ----------
    n : int
        Number of cells. Paper: dx = 1e-2 on L = 2, so n = 200. Must be even
        (so that the mid-tube point x = L/2 is a node), at least 4 (the
        stencils reach two nodes inwards from each end) and at most
        :data:`N_MAX`.
    layout : {"staggered", "paper", "staggered4"}
        Where the unknowns live (``docs/layouts.md``). "staggered" (default):
        the velocity at the midpoints and the viscous part of T2 at the
        nodes, with no undamped grid-scale modes. "paper": the paper's
        layout, u at the nodes. "staggered4": the staggered unknowns with
        fourth-order stencils on a graded grid, finer next to the clamped ends
        (n >= 8; membrane wall, uniform tube).
    """

    n: int = 200
    layout: str = "staggered"

    def __post_init__(self) -> None:
        n = check_int("n", self.n, 4, N_MAX)
        if n % 2:
            raise ValueError(
                f"n = {shown(self.n)} is odd; admissible: even integers in [4, {N_MAX}] "
                "(x = L/2 must be a grid node)"
            )
        object.__setattr__(self, "n", n)
        if not isinstance(self.layout, str) or self.layout not in LAYOUT_NAMES:
            raise ValueError(
                f"layout = {self.layout!r} is not known; admissible: {', '.join(LAYOUT_NAMES)}"
            )

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)
