"""The semi-discrete model F(t, y, y') = 0: what both grid layouts share.

Equations (paper, sections 2-3; notation of ``docs/model.md``, section "Equations"):

    (M)  u_t + u u_x + p_x - f = 0,          f = -8 u / (Re R^2)            (3.1), (3.2)
    (C)  R_t + (R/2) u_x + u R_x = 0                                         (3.4)
    (X)  R_x (T1 - T2) + R (T1)_x - tau R R_x = 0,  tau = -4 u / (Re R)     (3.5.1), (3.3)
    (P)  -R_xx T1 / (1 + R_x^2)^(3/2) + T2 / (R (1 + R_x^2)^(1/2)) - p = 0  (3.5.2)

with T1, T2 the viscoelastic tensions (2.3).  How these are discretised is
the layout's business (:mod:`artery_dae.layouts`); this module holds what the
solvers see of any layout: the residual, the Jacobians dF/dy and dF/dy'
assembled on one fixed sparsity pattern (the union of both), so that the
iteration matrix dF/dy + cj dF/dy' of IDA and of the trapezoidal rule is one
vector of values in canonical CSC order, which maps without search onto
LAPACK band storage, SUNDIALS' band or sparse matrices, or a dense array.
"""

from __future__ import annotations

import numpy as np
import scipy

from . import model_parameters as _parameters
from .fluid import Friction
from .grid import Layout
from .model_inputs import ModelEnds, ModelGrid, ModelPhysics

#: Which unknown's row holds which equation ("E": the wall law at an end node whose
#: radius is an unknown, a free end radius).
ROW_OF = {"M": "u", "C": "R", "X": "S", "P": "p", "E": "R"}


def check_layout_takes(model_class: type[SemiDiscreteDAE], ends: ModelEnds,
                       physics: ModelPhysics | None = None) -> None:
    """Refuse end conditions the layout cannot take (a flux end in a layout without
    :attr:`SemiDiscreteDAE.takes_flux`) and a geometry it cannot take (R_u(x) not
    constant in a layout without :attr:`SemiDiscreteDAE.takes_geometry`).

    Raises
    ------
    ValueError
        Naming the layout, the condition and the admissible layout.
    """
    gives = (ends.left.gives, ends.right.gives)
    if physics is not None and not physics.geometry.uniform and not model_class.takes_geometry:
        raise ValueError(
            f"layout = {model_class.layout_class.name!r} does not take a non-uniform tube "
            f"({physics.geometry.kind}); admissible: layout = 'staggered'")
    if "flux" in gives and not model_class.takes_flux:
        side = gives.index("flux")
        kind = (ends.left, ends.right)[side].kind
        raise ValueError(
            f"layout = {model_class.layout_class.name!r} does not take an end condition "
            f"that prescribes the flux ({('inflow', 'outflow')[side]} {kind!r}); "
            "admissible: layout = 'staggered'"
        )


class SemiDiscreteDAE:
    """The discretised problem F(t, y, y') = 0 on one grid layout.

    Parameters
    ----------
    physics : PhysicalParameters
    grid : GridParameters
    ends : Ends
        The conditions at x = 0 and x = L (:mod:`artery_dae.ends`): the
        clamp of the wall and the fluid condition at each end. A condition
        that owns unknowns gets them at its end of y, with its equations in
        their rows.

    Notes
    -----
    Subclasses (one per layout) define ``layout_class``, :meth:`_core_residual`
    and :meth:`_jacobian_terms` (on the grid's part of y, with the end
    pressures in ``self._p_ends``) and ``_point_sets`` (the point numbers at
    which each family of equations is written).  The residual reuses work
    buffers owned by the instance: one instance must not be evaluated from
    two threads at once.
    """

    layout_class: type[Layout] = Layout
    #: Whether the layout takes an end condition that gives the end flux.
    takes_flux: bool = False
    #: Whether the layout takes an undeformed radius R_u(x) that is not constant.
    takes_geometry: bool = False
    #: The pressure of the family's rest state (:meth:`flat_state`): the steady state's
    #: continuation in the end pressures starts there.
    rest_pressure_of_p_ref: bool = False

    def __init__(self, physics: ModelPhysics, grid: ModelGrid, ends: ModelEnds) -> None:
        self.physics = physics
        #: The wall law: elastic tensions (2.2) and the viscous part of (2.3).
        self.wall = physics.wall_law
        self.grid = grid
        self._ends = ends
        sides = (ends.left, ends.right)
        # A condition that gives the end flux leaves the end pressure to the layout: one
        # more (algebraic) unknown at that end, first of its places.
        flux = tuple(e.gives == "flux" for e in sides)
        check_layout_takes(type(self), ends, physics)
        #: The undeformed tube (R_u(x), the clamp radii).
        self.geometry = physics.geometry
        #: R = the clamp radius at x = 0 and x = L where the wall is clamped.
        self.R_clamp = self.geometry.clamp_radii
        #: The friction f (3.2) and the wall shear tau (3.3) of the fluid.
        self.friction = Friction(physics.Re, physics.zeta)
        self.layout = self.layout_class(
            grid.n, physics.L, end_sizes=tuple(e.size + f for e, f in zip(sides, flux,
                                                                          strict=True)),
            end_pressures=tuple(e.owns_pressure or f for e, f in zip(sides, flux,
                                                                     strict=True)),
        )
        self.n = grid.n
        self.dx = self.layout.dx
        #: R_u at the n+1 nodes and at the n midpoints (constant arrays for the straight
        #: tube), and their inverses, which the stretches lambda2 = R / R_u read.
        self.R_u_nodes = self.geometry.radius(self.layout.x)
        self.R_u_mid = self.geometry.radius(self.layout.x_midpoints)
        self.inv_R_u_nodes = 1.0 / self.R_u_nodes
        self.inv_R_u_mid = 1.0 / self.R_u_mid
        self.size = self.layout.size
        # 1/Re, 0 for the inviscid fluid: the friction terms vanish identically.
        self.inv_Re = 0.0 if physics.Re is None else 1.0 / physics.Re
        self.differential = self.layout.differential_mask(physics.gamma)
        #: Places in y of each end condition's own unknowns (after the layout's end
        #: pressure at a flux end).
        self.cond_slots = tuple(slots[int(f)::] for slots, f in
                                zip(self.layout.end_slots, flux, strict=True))
        for side, cond in enumerate(sides):
            self.differential[self.cond_slots[side]] = cond.differential
        #: The flux ends: (side, condition, place of the end pressure, row of the end
        #: equation it replaces (the layout's, :meth:`_flux_row`)).
        self._flux = [(side, cond, int(self.layout.end_slots[side][0]), self._flux_row(side))
                      for side, cond in enumerate(sides) if flux[side]]
        for _, _, p_slot, row in self._flux:
            self.differential[[p_slot, row]] = False
        self.algebraic_idx = np.flatnonzero(~self.differential)
        self._p_ends = (0.0, 0.0)
        self._core = self.layout.core
        self._owned = [(side, cond) for side, cond in enumerate(sides) if cond.size]
        self._plain = not (self._owned or self._flux)
        self._allocate(float)
        self._build_pattern()

    def _allocate(self, dtype: type, batch: int | None = None) -> None:
        """The residual's work buffers, of ``dtype`` (float; complex in the twin that the
        complex-step sensitivities evaluate, :mod:`artery_dae.solvers.sensitivity`), of
        shape (n + 1,) or, with ``batch``, (n + 1, batch): a layout whose residual is
        written on slices of the first axis then evaluates states of shape (size, batch)."""
        shape = (self.n + 1,) if batch is None else (self.n + 1, batch)
        self._R = np.empty(shape, dtype=dtype)
        self._S = np.empty(shape, dtype=dtype)
        self._p = np.empty(shape, dtype=dtype)
        self._Rt = np.zeros(shape, dtype=dtype)
        self._St = np.zeros(shape, dtype=dtype)
        self._R[0], self._R[-1] = self.R_clamp
        self._S[0], self._S[-1] = self._ends.clamp.S_ends(self.physics.L_u)
        self._setup()

    def _setup(self) -> None:
        """Layout-specific buffers (called before the pattern is built), of the dtype of
        the node buffers (``self._R.dtype``)."""

    # ------------------------------------------------------------- the ends
    @property
    def ends(self) -> ModelEnds:
        """The end conditions."""
        return self._ends

    @ends.setter
    def ends(self, ends: ModelEnds) -> None:
        # Another set of ends of the same structure (the steady state's continuation in
        # the end pressures); a different structure needs a new model.
        if ends.sizes != self._ends.sizes or ends.gives != self._ends.gives:
            raise ValueError("the end conditions own other unknowns; build a new model")
        self._ends = ends
        # The residual reads the conditions that own unknowns or give a flux from these
        # lists: they follow the new ends (a changed R1, a complex-step copy).
        sides = (ends.left, ends.right)
        self._owned = [(side, sides[side]) for side, _ in self._owned]
        self._flux = [(side, sides[side], p_slot, row) for side, _, p_slot, row in self._flux]

    #: The former name of :attr:`ends` (a pair of prescribed pressures is callable, t ->
    #: (p(0, t), p(L, t))).
    pressures = ends

    def end_pressures(self, t: float, y: np.ndarray) -> tuple[float, float]:
        """(p(0, t), p(L, t)) of state y: given, or the end conditions' own unknowns."""
        slots = self.cond_slots
        ends = self._ends
        p = [ends.left.pressure(t, y[slots[0]]) if ends.left.gives == "pressure" else None,
             ends.right.pressure(t, y[slots[1]]) if ends.right.gives == "pressure" else None]
        for side, _, p_slot, _ in self._flux:
            p[side] = y[p_slot]
        return p[0], p[1]

    def end_pressure_slot(self, side: int) -> int | None:
        """The place in y of the end pressure at end ``side`` when it is an unknown (owned
        by the condition, or by the layout at a flux end); None when it is given."""
        place = self.layout.index("p", [0 if side == 0 else self.n])[0]
        return None if place < 0 else int(place)

    def _flux_row(self, side: int) -> int:
        """The row of the layout's equation that a flux at end ``side`` replaces (a layout
        that takes fluxes defines it)."""
        raise NotImplementedError

    def _flux_residual(self, t: float, y: np.ndarray, yp: np.ndarray, out: np.ndarray,
                       side: int, Q: float, Q_t: float) -> None:
        """The end equations of a flux Q (rate Q_t) at end ``side``, into ``out`` (rows
        :meth:`_flux_row` and the end pressure's), after the grid's residual."""
        raise NotImplementedError

    def _flux_terms(self, t: float, y: np.ndarray, yp: np.ndarray, side: int, Q: float,
                    Q_t: float) -> list:
        """The Jacobian terms of :meth:`_flux_residual` (explicit rows and columns)."""
        raise NotImplementedError

    def end_radius_slot(self, side: int) -> int | None:
        """The place in y of R at end ``side`` when it is an unknown (a free end radius);
        None when the wall is clamped there."""
        place = self.layout.index("R", [0 if side == 0 else self.n])[0]
        return None if place < 0 else int(place)

    def end_radius(self, y: np.ndarray, side: int):
        """R at end ``side``: the clamp radius, or the unknown of a free end radius."""
        place = self.end_radius_slot(side)
        return self.R_clamp[side] if place is None else y[place]

    def end_flow(self, y: np.ndarray, side: int) -> float:
        """Q = R^2 u at end ``side`` (0: x = 0, 1: x = L), the flow an end condition is
        fed (:meth:`end_flow_gradient`)."""
        Q = self.end_flow_gradient(y, side)[0]
        return Q if np.iscomplexobj(Q) else float(Q)  # complex: the complex-step derivative

    def end_flow_gradient(self, y: np.ndarray, side: int):
        """(Q, places in y, dQ/dy there) of the end flow: here R_end^2 times the nodal
        velocity at the end (an extrapolation of the velocity unknowns); a layout whose
        end cell conserves the volume overrides it with the flux that cell passes on."""
        points, w = self.layout.end_velocity_weights(side)
        u_idx = self.layout.index("u", points)
        R_end = self.end_radius(y, side)
        u_end = w @ y[u_idx]
        R_slot = self.end_radius_slot(side)
        if R_slot is None:
            return R_end ** 2 * u_end, u_idx, R_end ** 2 * w
        # A free end radius: Q = R^2 u depends on it as well.
        return (R_end ** 2 * u_end, np.append(u_idx, R_slot),
                np.append(R_end ** 2 * w, 2.0 * R_end * u_end))

    # ------------------------------------------------------------ parameters
    @property
    def parameters(self) -> dict[str, float]:
        """The physical parameters the residual reads at call time (name -> value):
        :func:`artery_dae.model_parameters.parameter_values`."""
        return _parameters.parameter_values(self)

    def set_parameters(self, **values: float) -> None:
        """Change c, c1, c3, gamma, eps, St or p_left in place, without rebuilding the
        discretisation (:func:`artery_dae.model_parameters.set_parameters`)."""
        _parameters.set_parameters(self, **values)

    def with_parameters(self, **values: float):
        """Context manager: the model with ``values``, restored on exit."""
        return _parameters.with_parameters(self, **values)

    def parameter_derivative(
        self, t: float, y: np.ndarray, yp: np.ndarray, name: str
    ) -> np.ndarray:
        """dF/dtheta at (t, y, y') (:func:`artery_dae.model_parameters.parameter_derivative`)."""
        return _parameters.parameter_derivative(self, t, y, yp, name)

    # ------------------------------------------------------------------ state
    def fields(self, t: float, y: np.ndarray) -> dict[str, np.ndarray]:
        """Node fields u, R, S, p (length n+1, boundary values included) of one state."""
        fields = self.node_fields(np.array([t]), np.asarray(y)[None, :])
        return {name: f[0] for name, f in fields.items()}

    def node_fields(self, t: np.ndarray, Y: np.ndarray) -> dict[str, np.ndarray]:
        """Node fields of states Y (shape (m, size)) at times t: the grid's unknowns and the
        end conditions' values (clamp, end pressures).

        Returns a dict with "u", "R", "S", "p" of shape (m, n+1) (and
        "u_midpoints" in a layout with the velocity at the midpoints).
        """
        Y = np.asarray(Y)
        p = np.array([self.end_pressures(tk, yk) for tk, yk in zip(t, Y, strict=True)])
        p = p.reshape(len(t), 2)
        clamp = self._ends.clamp
        return self.layout.unpack(Y, self.R_clamp, clamp.S_ends(self.physics.L_u),
                                  (p[:, 0], p[:, 1]))

    def node_rates(self, t: np.ndarray, Y: np.ndarray, YP: np.ndarray) -> dict[str, np.ndarray]:
        """Time derivatives of the node fields of states Y with rates YP (shapes (m, size))
        at times t: d/dt of what :meth:`node_fields` returns.

        The fields are linear in y (the nodal velocity too), so their rates are the same
        map applied to y'; at the ends R and S are clamped (rate 0) and the end pressure's
        rate comes from its condition (:meth:`EndCondition.pressure_rate`).

        Returns a dict with "u", "R", "S", "p" (and "u_midpoints") of shape (m, n+1)
        ((m, n) for "u_midpoints"), in field units per unit time.
        """
        Y, YP = np.asarray(Y), np.asarray(YP)
        slots = self.cond_slots
        sides = (self._ends.left, self._ends.right)
        places = [self.end_pressure_slot(side) if e.gives == "flux" else None
                  for side, e in enumerate(sides)]
        p_t = np.array([[e.pressure_rate(tk, yk[s], ypk[s]) if place is None else ypk[place]
                         for e, s, place in zip(sides, slots, places, strict=True)]
                        for tk, yk, ypk in zip(t, Y, YP, strict=True)]).reshape(len(t), 2)
        return self.layout.unpack(YP, (0.0, 0.0), (0.0, 0.0), (p_t[:, 0], p_t[:, 1]),
                                  rates=True)

    @property
    def rest_pressure(self) -> float:
        """The pressure at which the undeformed tube is at rest (:meth:`flat_state`): 0 for
        the membrane, p_ref for a tube law."""
        return self.physics.p_ref if self.rest_pressure_of_p_ref else 0.0

    def flat_state(self) -> np.ndarray:
        """Undeformed tube at rest: R = R_u(x), S = x (L_u / L), u = 0, p the rest pressure
        (:attr:`rest_pressure`)."""
        lay = self.layout
        R = np.ones(self.n + 1) if self.geometry.uniform else self.R_u_nodes.copy()
        return lay.pack(np.zeros(lay.velocity_points.size), R,
                        lay.x * (self.physics.L_u / self.physics.L),
                        np.full(self.n + 1, self.rest_pressure))

    def embed(self, y_grid: np.ndarray) -> np.ndarray:
        """A state of this model from the grid's unknowns of a model with prescribed ends
        (the steady initial state): the end conditions' unknowns get their guess from the
        end pressure :meth:`end_pressure_guess` gives. Complex ``y_grid`` gives a complex
        state (the complex-step derivative of the start, :mod:`artery_dae.solvers.sensitivity`)."""
        y = np.zeros(self.size, dtype=np.result_type(y_grid, float))
        y[self._core] = y_grid
        p_inner = y[self.layout.indices("p")]
        for side, _, p_slot, _ in self._flux:
            y[p_slot] = self.end_pressure_guess(p_inner, side)
        for side, cond in self._owned:
            y[self.cond_slots[side]] = cond.guess(self.end_pressure_guess(p_inner, side),
                                                  self.end_flow(y, side))
        return y

    def end_pressure_guess(self, p_inner: np.ndarray, side: int):
        """The end pressure that :meth:`embed` starts an end condition from: here the
        pressure at the neighbouring inner node (``p_inner``: p at the inner nodes). A
        differential unknown of the condition keeps its start (the Windkessel's P_c), so the
        guess's error is an error of the run: a layout of higher order extrapolates."""
        return p_inner[0 if side == 0 else -1]

    # --------------------------------------------------------------- residual
    def residual(
        self, t: float, y: np.ndarray, yp: np.ndarray, out: np.ndarray | None = None
    ) -> np.ndarray:
        """F(t, y, y'), vectorised over the grid (``out`` is filled in place if given)."""
        if out is None:
            out = np.empty(self.size)
        if self._plain:
            self._p_ends = self._ends(t)
            return self._core_residual(t, y, yp, out)
        self._p_ends = self.end_pressures(t, y)
        c = self._core
        self._core_residual(t, y[c], yp[c], out[c])
        for side, cond in self._owned:
            slots = self.cond_slots[side]
            out[slots] = cond.residual(t, y[slots], yp[slots], self.end_flow(y, side))
        for side, cond, _, _ in self._flux:
            z, zp = y[self.cond_slots[side]], yp[self.cond_slots[side]]
            self._flux_residual(t, y, yp, out, side, cond.value(t, z),
                                cond.value_rate(t, z, zp))
        return out

    def _core_residual(
        self, t: float, y: np.ndarray, yp: np.ndarray, out: np.ndarray
    ) -> np.ndarray:
        """The grid's equations on the grid's part of y (end pressures in ``_p_ends``)."""
        raise NotImplementedError

    def _terms(self, t: float, y: np.ndarray, yp: np.ndarray) -> list:
        """The layout's Jacobian terms and those of the end conditions' equations."""
        if self._plain:
            self._p_ends = self._ends(t)
            return self._jacobian_terms(t, y, yp)
        self._p_ends = self.end_pressures(t, y)
        c = self._core
        terms = self._jacobian_terms(t, y[c], yp[c])
        for side, cond, _, _ in self._flux:
            z, zp = y[self.cond_slots[side]], yp[self.cond_slots[side]]
            terms.extend(self._flux_terms(t, y, yp, side, cond.value(t, z),
                                          cond.value_rate(t, z, zp)))
        for side, cond in self._owned:
            slots = self.cond_slots[side]
            Q, cols, dQ_dy = self.end_flow_gradient(y, side)
            dz, dzp, dQ = cond.derivatives(t, y[slots], yp[slots], float(Q))
            k = slots.size
            rows, cols_z = np.repeat(slots, k), np.tile(slots, k)
            terms.append(("y", None, rows, cols_z, None, dz.ravel()))
            terms.append(("yp", None, rows, cols_z, None, dzp.ravel()))
            terms.append(("y", None, np.repeat(slots, cols.size), np.tile(cols, k), None,
                          (dQ[:, None] * dQ_dy[None, :]).ravel()))
        return terms

    def _jacobian_terms(self, t: float, y: np.ndarray, yp: np.ndarray) -> list:
        """Partial derivatives as (kind, equation, points, unknown, offset, values).

        ``kind`` is "y" (dF/dy) or "yp" (dF/dy'); ``points`` names a key of
        ``_point_sets``; the unknown sits at point ``point + offset`` in the
        numbering of :meth:`Layout.index`.  Terms that land on the same matrix
        entry are summed when the values are assembled.  A term with
        ``equation`` None gives its rows and columns explicitly in place of
        ``points`` and ``unknown`` (the end conditions' equations).
        """
        raise NotImplementedError

    # --------------------------------------------------------------- Jacobian
    def _build_pattern(self) -> None:
        lay = self.layout
        terms = self._terms(0.0, self.flat_state(), np.zeros(self.size))
        rows, cols, kinds, lengths = [], [], [], []
        for kind, eq, where, var, off, _ in terms:
            if eq is None:
                r, c = where, var
            else:
                i = self._point_sets[where]
                r, c = lay.index(ROW_OF[eq], i), lay.index(var, i + off)
                for _, _, p_slot, row in self._flux:
                    # The equation that a flux end replaces moves to the end pressure's
                    # row (the layout's _flux_residual does the same).
                    r = np.where(r == row, p_slot, r)
            rows.append(r)
            cols.append(c)
            kinds.append(np.full(r.size, kind == "y"))
            lengths.append(r.size)
        rows = np.concatenate(rows)
        cols = np.concatenate(cols)
        is_y = np.concatenate(kinds)
        valid = cols >= 0
        N = self.size
        keys = np.unique(cols[valid] * N + rows[valid])
        self.nnz = keys.size
        self.cols = keys // N
        self.rows = keys % N
        pos = np.full(rows.size, self.nnz)
        pos[valid] = np.searchsorted(keys, cols[valid] * N + rows[valid])
        self._lengths = lengths
        self._offsets = np.concatenate([[0], np.cumsum(lengths)])
        self._raw = np.empty(rows.size)
        self._pos_y = np.where(is_y, pos, self.nnz)
        self._pos_yp = np.where(is_y, self.nnz, pos)
        self.lband = int(np.max(self.rows - self.cols))
        self.uband = int(np.max(self.cols - self.rows))
        self.indptr = np.searchsorted(self.cols, np.arange(N + 1)).astype(np.int64)

    def jacobian_values(
        self, t: float, y: np.ndarray, yp: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """dF/dy and dF/dy' as value vectors on the pattern (``rows``, ``cols``)."""
        terms = self._terms(t, y, yp)
        if len(terms) != len(self._lengths):
            raise RuntimeError("the Jacobian terms changed since the pattern was built")
        raw = self._raw
        off = self._offsets
        # Slice assignment broadcasts scalar terms without building arrays for them.
        for k, term in enumerate(terms):
            raw[off[k]:off[k + 1]] = term[5]
        m = self.nnz + 1
        J_y = np.bincount(self._pos_y, raw, minlength=m)[: self.nnz]
        J_yp = np.bincount(self._pos_yp, raw, minlength=m)[: self.nnz]
        return J_y, J_yp

    def iteration_matrix(self, t: float, y: np.ndarray, yp: np.ndarray, cj: float) -> np.ndarray:
        """Values of dF/dy + cj dF/dy' on the pattern."""
        J_y, J_yp = self.jacobian_values(t, y, yp)
        return J_y + cj * J_yp

    # ---------------------------------------------------------- conversions
    def to_banded(self, values: np.ndarray) -> np.ndarray:
        """LAPACK band storage ab[uband + i - j, j] = A[i, j] (scipy.linalg.solve_banded)."""
        ab = np.zeros((self.lband + self.uband + 1, self.size))
        ab[self.uband + self.rows - self.cols, self.cols] = values
        return ab

    def to_csc(self, values: np.ndarray) -> scipy.sparse.csc_matrix:
        """The matrix as scipy CSC on the fixed pattern (canonical, explicit zeros kept)."""
        # scipy loads its submodules on first use: scipy.sparse (about 0.1 s to import)
        # only for the sparse solver and the modes, the banded runs and ``artery-dae
        # --help`` never load it.
        return scipy.sparse.csc_matrix((values, self.rows.copy(), self.indptr.copy()),
                                       shape=(self.size, self.size))

    def to_dense(self, values: np.ndarray) -> np.ndarray:
        """The matrix as a dense array."""
        A = np.zeros((self.size, self.size))
        A[self.rows, self.cols] = values
        return A

    def sparsity(self) -> scipy.sparse.csc_matrix:
        """The structural pattern, ones at every entry (for SUNDIALS' sparse solver)."""
        return self.to_csc(np.ones(self.nnz))
