"""The map between physical (SI) values and the model's nondimensional units.

The model (docs/model.md) is nondimensional: its tube has radius R_u = 1 and its
reference pressure is p_ref = 10. A physical scene fixes three scales, a length R0, a
velocity U0 and the blood's density rho, and every other scale follows (docs/units.md):

==============  ===========================  ===================================
quantity        scale                        why
==============  ===========================  ===================================
length          R0                           radii and positions
velocity        U0
time            R0 / U0
pressure        rho U0^2                     the momentum equation with density 1
flow rate       pi R0^2 U0                   the model's flow is Q = R^2 u (no pi)
resistance      rho U0 / (pi R0^2)           pressure / flow
compliance      pi R0^3 / (rho U0^2)         flow * time / pressure
tension         rho U0^2 R0                  pressure * length (membrane tensions)
viscosity       rho U0 R0                    Pa s; mu in model units is 1 / Re
==============  ===========================  ===================================

Pressures map without an offset: p = P / (rho U0^2), P the transmural pressure (the
benchmark's gauge pressure, the outside at 0), so P = 0 stays p = 0 and the model's
transmural-pressure checks keep their meaning. This module is plain arithmetic (no pint):
:mod:`artery_dae.units` parses the inputs into the SI floats it takes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from artery_dae.checks import check_range

#: The kinds of quantity :meth:`Scaling.to_model` and :meth:`Scaling.from_model` convert,
#: with their SI units.
KINDS = {
    "length": "m",
    "time": "s",
    "velocity": "m/s",
    "pressure": "Pa",
    "flow": "m^3/s",
    "resistance": "Pa s m^-3",
    "compliance": "m^3/Pa",
    "tension": "N/m",
    "viscosity": "Pa s",
}

#: The paper's reference pressure (section 4), which :meth:`Scaling.for_vessel` maps P_d to.
P_REF = 10.0

#: The model wave speed :meth:`Scaling.for_wave_speed` gives a scene without a reference
#: pressure: between the two periodic scenes' 5.3 (UTA) and 6.5 (CCA) under
#: :meth:`Scaling.for_vessel`.
C0_MODEL = 6.0


def wave_speed(E: float, h: float, r_d: float, rho: float) -> float:
    """The linear wave speed of the benchmark's elastic tube law [m/s].

    c0 = sqrt(beta sqrt(A_d) / (2 rho)) = sqrt(2 E h / (3 rho r_d)), with
    beta = (4/3) sqrt(pi) E h / A_d (Boileau et al. 2015); E [Pa], h, r_d [m], rho [kg/m^3].
    """
    return math.sqrt(2.0 * E * h / (3.0 * rho * r_d))


def tube_law_beta(E: float, h: float, r_d: float) -> float:
    """The benchmark's beta = (4/3) sqrt(pi) E h / A_d [Pa/m] of P = P_d + beta (sqrt(A) -
    sqrt(A_d)), A_d = pi r_d^2."""
    return 4.0 / 3.0 * math.sqrt(math.pi) * E * h / (math.pi * r_d**2)


def characteristic_impedance(rho: float, c0: float, r_d: float) -> float:
    """Z0 = rho c0 / A_d [Pa s m^-3], A_d = pi r_d^2: a reflection-free load's resistance."""
    return rho * c0 / (math.pi * r_d**2)


@dataclass(frozen=True)
class Scaling:
    """The three scales a scene fixes; every other scale follows (module docstring).

    Parameters
    ----------
    R0 : float
        Length scale [m]: the vessel's reference radius r_d, so that R_u = 1.
    U0 : float
        Velocity scale [m/s].
    rho : float
        The blood's density [kg/m^3] (the model's fluid has density 1).
    """

    R0: float
    U0: float
    rho: float

    def __post_init__(self) -> None:
        for name in ("R0", "U0", "rho"):
            check_range(name, getattr(self, name), 0.0, low_open=True)

    # -- how a scene fixes U0 ------------------------------------------------------------

    @classmethod
    def for_vessel(cls, r_d: float, rho: float, P_d: float, p_ref: float = P_REF) -> Scaling:
        """The scaling of a vessel whose radius is r_d at the reference pressure P_d.

        R0 = r_d (so R_u = 1) and U0 = sqrt(P_d / (rho p_ref)): the pressure scale is
        rho U0^2 = P_d / p_ref, so that P_d is the model's p_ref (10, the paper's), and
        the physiological pressures (CCA 10.9-16.6 kPa) are model pressures of 10-15 with
        wave speeds of 5-7, where the paper's model was run (docs/units.md).

        Parameters
        ----------
        r_d : float
            The radius at P_d [m].
        rho : float
            Density [kg/m^3].
        P_d : float
            The reference (diastolic) transmural pressure [Pa], > 0. A scene with P_d = 0
            (the benchmark's single pulse) takes :meth:`for_wave_speed`.
        p_ref : float
            The model pressure P_d maps to.
        """
        check_range("r_d", r_d, 0.0, low_open=True)
        check_range("rho", rho, 0.0, low_open=True)
        check_range("p_ref", p_ref, 0.0, low_open=True)
        check_range("P_d", P_d)
        if not P_d > 0:
            raise ValueError(
                f"P_d = {P_d!r} is out of range; admissible: a reference pressure > 0 "
                "(a vessel with P_d = 0 takes Scaling.for_wave_speed)"
            )
        return cls(R0=r_d, U0=math.sqrt(P_d / (rho * p_ref)), rho=rho)

    @classmethod
    def for_wave_speed(cls, r_d: float, rho: float, c0: float,
                       c0_model: float = C0_MODEL) -> Scaling:
        """The scaling of a vessel without a reference pressure: R0 = r_d, U0 = c0 / c0_model.

        The wave speed in model units is then c0_model (6 by default, that of the
        periodic scenes under :meth:`for_vessel`).
        """
        check_range("r_d", r_d, 0.0, low_open=True)
        check_range("rho", rho, 0.0, low_open=True)
        check_range("c0", c0, 0.0, low_open=True)
        check_range("c0_model", c0_model, 0.0, low_open=True)
        return cls(R0=r_d, U0=c0 / c0_model, rho=rho)

    # -- the scales ---------------------------------------------------------------------

    @property
    def length(self) -> float:
        """Length scale R0 [m]."""
        return self.R0

    @property
    def velocity(self) -> float:
        """Velocity scale U0 [m/s]."""
        return self.U0

    @property
    def time(self) -> float:
        """Time scale R0 / U0 [s]."""
        return self.R0 / self.U0

    @property
    def pressure(self) -> float:
        """Pressure and wall-stress scale rho U0^2 [Pa]."""
        return self.rho * self.U0**2

    @property
    def flow(self) -> float:
        """Flow-rate scale pi R0^2 U0 [m^3/s]: the model's Q = R^2 u is the area pi R^2
        without its pi times u, so Q_phys = pi R0^2 U0 Q_model."""
        return math.pi * self.R0**2 * self.U0

    @property
    def resistance(self) -> float:
        """Resistance scale pressure / flow = rho U0 / (pi R0^2) [Pa s m^-3]."""
        return self.pressure / self.flow

    @property
    def compliance(self) -> float:
        """Compliance scale flow * time / pressure = pi R0^3 / (rho U0^2) [m^3/Pa]."""
        return self.flow * self.time / self.pressure

    @property
    def tension(self) -> float:
        """Membrane-tension scale rho U0^2 R0 [N/m]."""
        return self.pressure * self.R0

    @property
    def viscosity(self) -> float:
        """Dynamic-viscosity scale rho U0 R0 [Pa s]: mu / (rho U0 R0) = 1 / Re."""
        return self.rho * self.U0 * self.R0

    def scale(self, kind: str) -> float:
        """The SI value of one model unit of ``kind`` (a key of :data:`KINDS`)."""
        if kind not in KINDS:
            raise ValueError(f"kind = {kind!r} is not known; admissible: one of {list(KINDS)}")
        return getattr(self, kind)

    def to_model(self, value: Any, kind: str) -> Any:
        """An SI value (a number or a numpy array) of ``kind`` in model units."""
        return value / self.scale(kind)

    def from_model(self, value: Any, kind: str) -> Any:
        """A model value (a number or a numpy array) of ``kind`` in SI units."""
        return value * self.scale(kind)

    # -- the dimensionless numbers of the model -----------------------------------------

    def reynolds(self, mu: float, zeta: float = 2.0) -> float | None:
        """The model's Re for the viscosity mu [Pa s] and the profile exponent zeta.

        The benchmark's friction -2 (zeta + 2) pi mu Q / (rho A), divided by A (its
        momentum equation is in Q = A U), is -2 (zeta + 2) mu U / (rho r^2), in model
        units -2 (zeta + 2) u / (Re R^2) with Re = rho U0 R0 / mu. The model's (3.2) is
        -8 u / (Re R^2), zeta = 2 (Poiseuille); another zeta is the same term with the
        effective Re 4 Re / (zeta + 2), which this returns (the membrane wall's shear
        stress tau = -4 u / (Re R) of (3.3) is Poiseuille's: keep zeta = 2 there).
        mu = 0 is the inviscid fluid: None (the model's Re = None).
        """
        check_range("mu", mu, 0.0)
        check_range("zeta", zeta, -2.0, low_open=True)
        if mu == 0:
            return None
        return 4.0 / (zeta + 2.0) * self.viscosity / mu

    def beta(self, E: float, h: float, r_d: float) -> float:
        """The model's tube-law stiffness beta of p = p_ref + beta (R / R_u - 1) + ...

        The benchmark's P = P_d + beta' (sqrt(A) - sqrt(A_d)) is, in the radius,
        P = P_d + beta' sqrt(pi) r_d (r / r_d - 1), so beta = beta' sqrt(pi) r_d /
        (rho U0^2) = 4 E h / (3 r_d rho U0^2), with R_u = r_d / R0. Its linear wave speed
        sqrt(beta / 2) (continuity R_t + (R/2) u_x = 0 at R = 1) is c0 / U0.
        """
        for name, value in (("E", E), ("h", h), ("r_d", r_d)):
            check_range(name, value, 0.0, low_open=True)
        return tube_law_beta(E, h, r_d) * math.sqrt(math.pi) * r_d / self.pressure

    def wall_viscosity(self, Gamma: float) -> float:
        """The model's gamma of the tube law's viscous term gamma dR/dt / R_u.

        Gamma [Pa s] is the coefficient of the physical term Gamma (dr/dt) / r_d; in model
        units it is Gamma / (rho U0 R0), the viscosity scale.
        """
        check_range("Gamma", Gamma, 0.0)
        return Gamma / self.viscosity
