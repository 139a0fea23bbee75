"""Mechanical modes of the actuator and the stepped column with initial crookedness.

Two models, both finite-element (Euler-Bernoulli beam elements, Hermite cubic
shape functions, consistent mass, consistent geometric stiffness):

* a **stepped beam**: one chain of segments between two pins (different EI and
  mass per length per segment), rigidly jointed or with a rotational spring at
  each joint.  This is seed 000 §2.2.2's "stepped continuous column" (cylinder
  segment EI_1, rod segment EI_2, the interface a point with a crookedness
  kink), and the model the closed-form tests check;
* the **actuator beam**: the cylinder tube (cap pin to rod-end bearing) and the
  piston rod (piston to rod pin) as two beams that overlap between the piston
  bearing and the rod-end bearing and are tied laterally at those two bearings
  (rotations free at each bearing: a single bearing carries a lateral force,
  the *pair* carries a moment as a couple).  This is the beam model of seed 000
  §2.3.2 (its Reference 5: "the hydraulic cylinder wall and piston rod were
  considered as beams, interacting at the piston and rod end bearing").  The
  bearings are rigid laterally (the hydrostatic film stiffness is not modelled).

The lateral natural frequencies solve K phi = omega^2 M phi, the elastic
critical load K phi = P K_g phi, and the crookedness response
(K - P K_g) v = P K_g w0 (w0 the stress-free, kinked initial shape; v the
elastic deflection; bending moment EI v'').  Derivations, assumptions and the
Series 500 numbers are in docs/physics/beam-modes.md.

SI floats inside; the model builders vectorise over a batch of geometries with
the same mesh topology (one per actuator extension).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hydroservo.calcs.registry import I, O, Q, calc
from hydroservo.calcs.stiffness import oil_column_stiffness
from hydroservo.calcs.structure import (
    column_critical_stress,
    transition_slenderness,
    tube_area,
    tube_moment_of_inertia,
    tube_section_modulus,
)
from hydroservo.errors import CalculationError, InputError

_SEED = "seed 000 (Series 500 hydrostatic servojack)"
TWO_PI = 2.0 * math.pi

# ---------------------------------------------------------------------------
# Element matrices and assembly
# ---------------------------------------------------------------------------


def beam_element_matrices(length, flexural_rigidity, mass_per_length):
    """Stiffness, consistent mass and geometric stiffness (unit compressive axial
    force) of Euler-Bernoulli beam elements, DOFs (w1, theta1, w2, theta2).

    K = EI/L^3 [12 6L -12 6L; 6L 4L^2 -6L 2L^2; ...],
    M = mL/420 [156 22L 54 -13L; 22L 4L^2 13L -3L^2; ...],
    K_g = 1/(30 L) [36 3L -36 3L; 3L 4L^2 -3L -L^2; ...].
    Source: Przemieniecki, Theory of Matrix Structural Analysis (1968) §5.3,
    §11.3, §15.2 (Hermite cubic interpolation of w).  Broadcasts over arrays of
    elements; returns three arrays of shape (..., 4, 4).
    """
    L = np.asarray(length, dtype=float)
    ei = np.broadcast_to(np.asarray(flexural_rigidity, dtype=float), L.shape)
    m = np.broadcast_to(np.asarray(mass_per_length, dtype=float), L.shape)
    L2 = L * L
    o = np.ones_like(L)

    def mat(rows):
        return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)

    k = mat([[12 * o, 6 * L, -12 * o, 6 * L], [6 * L, 4 * L2, -6 * L, 2 * L2],
             [-12 * o, -6 * L, 12 * o, -6 * L], [6 * L, 2 * L2, -6 * L, 4 * L2]]) * (ei / L**3)[..., None, None]
    mm = mat([[156 * o, 22 * L, 54 * o, -13 * L], [22 * L, 4 * L2, 13 * L, -3 * L2],
              [54 * o, 13 * L, 156 * o, -22 * L], [-13 * L, -3 * L2, -22 * L, 4 * L2]]) * (m * L / 420.0)[..., None, None]
    kg = mat([[36 * o, 3 * L, -36 * o, 3 * L], [3 * L, 4 * L2, -3 * L, -L2],
              [-36 * o, -3 * L, 36 * o, -3 * L], [3 * L, -L2, -3 * L, 4 * L2]]) / (30.0 * L)[..., None, None]
    return k, mm, kg


@dataclass
class BeamModel:
    """Assembled FE model of a batch of B geometries with one mesh topology.

    ``K``, ``M``, ``Kg`` are (B, n, n) over the free DOFs (pins removed).
    ``Kg`` is for a unit compressive load P (element axial force N_e = P a_e,
    ``axial`` the a_e).  ``beams`` maps a beam name to (node x (B, nn), index of
    each node's lateral DOF among the free ones, -1 at a pin).  ``elements``
    keeps what the crookedness and moment recovery need.
    """

    K: np.ndarray
    M: np.ndarray
    Kg: np.ndarray
    beams: dict
    element_dofs: np.ndarray  # (ne, 4) free-DOF index, -1 where fixed
    element_length: np.ndarray  # (B, ne)
    element_ei: np.ndarray  # (B, ne)
    element_axial: np.ndarray  # (ne,)
    element_beam: list  # beam name per element
    element_x: np.ndarray  # (B, ne, 2) end coordinates

    @property
    def batch(self) -> int:
        return self.K.shape[0]


class _Mesh:
    """Book-keeping of DOFs, elements and fixed DOFs while a model is built."""

    def __init__(self, batch: int):
        self.B = batch
        self.ndof = 0
        self.fixed: set[int] = set()
        self.el_dofs, self.el_len, self.el_ei, self.el_m, self.el_ax, self.el_beam, self.el_x = [], [], [], [], [], [], []
        self.springs: list[tuple[int, int, np.ndarray]] = []
        self.beams: dict[str, tuple[list, list]] = {}

    def dof(self) -> int:
        self.ndof += 1
        return self.ndof - 1

    def node(self) -> list[int]:
        return [self.dof(), self.dof()]

    def add_element(self, beam, n1, n2, x1, x2, ei, m, axial):
        self.el_dofs.append([n1[0], n1[1], n2[0], n2[1]])
        self.el_len.append(x2 - x1)
        self.el_ei.append(np.broadcast_to(ei, (self.B,)))
        self.el_m.append(np.broadcast_to(m, (self.B,)))
        self.el_ax.append(axial)
        self.el_beam.append(beam)
        self.el_x.append(np.stack([x1, x2], axis=-1))

    def add_nodes(self, beam, node, x):
        nodes, xs = self.beams.setdefault(beam, ([], []))
        nodes.append(node)
        xs.append(x)

    def build(self) -> BeamModel:
        B, n = self.B, self.ndof
        dofs = np.array(self.el_dofs, dtype=int)
        length = np.stack(self.el_len, axis=-1)  # (B, ne)
        if np.any(length <= 0.0):
            raise CalculationError("beam model: an element of zero or negative length (check the geometry)")
        ei = np.stack(self.el_ei, axis=-1)
        m = np.stack(self.el_m, axis=-1)
        ax = np.array(self.el_ax, dtype=float)
        ke, me, kge = beam_element_matrices(length, ei, m)
        kge = kge * ax[None, :, None, None]
        K, M, Kg = (np.zeros((B, n, n)) for _ in range(3))
        rows = np.broadcast_to(dofs[:, :, None], (len(dofs), 4, 4))
        cols = np.broadcast_to(dofs[:, None, :], (len(dofs), 4, 4))
        for glob, loc in ((K, ke), (M, me), (Kg, kge)):
            for b in range(B):
                np.add.at(glob[b], (rows, cols), loc[b])
        for i, j, k in self.springs:
            K[:, i, i] += k
            K[:, j, j] += k
            K[:, i, j] -= k
            K[:, j, i] -= k
        free = np.array([i for i in range(n) if i not in self.fixed], dtype=int)
        index = -np.ones(n, dtype=int)
        index[free] = np.arange(free.size)
        sub = np.ix_(np.arange(B), free, free)
        beams = {name: (np.stack(xs, axis=-1), index[[nd[0] for nd in nodes]], index[[nd[1] for nd in nodes]])
                 for name, (nodes, xs) in self.beams.items()}
        return BeamModel(K[sub], M[sub], Kg[sub], beams, index[dofs], length, ei, ax, list(self.el_beam),
                         np.stack(self.el_x, axis=1))


def _batch(x) -> np.ndarray:
    return np.atleast_1d(np.asarray(x, dtype=float))


def stepped_beam(lengths, flexural_rigidity, mass_per_length=None, *, axial=None, joint_stiffness=None,
                 elements_per_segment: int = 24) -> BeamModel:
    """Pinned-pinned stepped beam: segments of ``lengths`` (each may be a batch
    array), ``flexural_rigidity`` EI and ``mass_per_length`` per segment, in order
    from the first pin.  ``axial``: share of the compressive load in each segment
    (default 1: a column under end load P).  ``joint_stiffness``: per joint, a
    rotational spring (N m/rad) between the segments, or None / inf for a rigid
    joint (the default everywhere).

    Source: seed 000 §2.2.2 (stepped continuous column: EI_1 y_1'' + P y_1 = 0,
    EI_2 y_2'' + P y_2 = 0, y = 0 at both pins, y continuous at the interface);
    Timoshenko & Gere, Theory of Elastic Stability (1961) §2.10.
    """
    nseg = len(lengths)
    if nseg < 1:
        raise InputError("lengths", lengths, "needs at least one segment")
    if elements_per_segment < 1:
        raise InputError("elements_per_segment", elements_per_segment, "must be at least 1")
    segs = [_batch(v) for v in lengths]
    B = max(s.size for s in segs)
    segs = [np.broadcast_to(s, (B,)) for s in segs]
    for i, s in enumerate(segs):
        if np.any(s <= 0):
            raise InputError(f"lengths[{i}]", s.tolist(), "must be positive")
    ei = list(flexural_rigidity)
    m = list(mass_per_length) if mass_per_length is not None else [1.0] * nseg
    ax = list(axial) if axial is not None else [1.0] * nseg
    js = list(joint_stiffness) if joint_stiffness is not None else [None] * (nseg - 1)
    for nm, v, want in (("flexural_rigidity", ei, nseg), ("mass_per_length", m, nseg), ("axial", ax, nseg),
                        ("joint_stiffness", js, nseg - 1)):
        if len(v) != want:
            raise InputError(nm, v, f"needs {want} values (one per segment{' joint' if nm == 'joint_stiffness' else ''})")
    for i, v in enumerate(ei):
        if np.any(np.asarray(v) <= 0):
            raise InputError(f"flexural_rigidity[{i}]", v, "must be positive")
    mesh = _Mesh(B)
    x0 = np.zeros(B)
    node = mesh.node()
    mesh.fixed.add(node[0])
    mesh.add_nodes("beam", node, x0)
    ne = elements_per_segment
    for s in range(nseg):
        for e in range(ne):
            x1 = x0 + segs[s] * e / ne
            x2 = x0 + segs[s] * (e + 1) / ne
            nxt = mesh.node()
            mesh.add_element("beam", node, nxt, x1, x2, ei[s], m[s], ax[s])
            node = nxt
            mesh.add_nodes("beam", node, x2)
        x0 = x0 + segs[s]
        if s < nseg - 1 and js[s] is not None and math.isfinite(js[s]):
            if js[s] <= 0:
                raise InputError(f"joint_stiffness[{s}]", js[s], "must be positive (None for a rigid joint)")
            rot = mesh.dof()  # the next segment starts with its own rotation
            mesh.springs.append((node[1], rot, np.broadcast_to(float(js[s]), (B,))))
            node = [node[0], rot]
    mesh.fixed.add(node[0])
    return mesh.build()


def actuator_beam(pin_length, tube_length, rod_length, tube_flexural_rigidity, tube_mass_cap_side,
                  tube_mass_rod_side, rod_flexural_rigidity, rod_mass_per_length, *,
                  elements: tuple[int, int, int] = (16, 6, 16)) -> BeamModel:
    """The actuator between its pins as two beams tied at the two bearings.

    Tube from the cap pin (x = 0) to the rod-end bearing (x = ``tube_length``);
    rod from the piston (x_p = ``pin_length`` - ``rod_length``) to the rod pin
    (x = ``pin_length``).  Between x_p and the rod-end bearing the rod runs inside
    the tube; the two beams share the lateral displacement at the piston bearing
    (x_p) and at the rod-end bearing, rotations independent.  Mass per length:
    ``tube_mass_cap_side`` over [0, x_p] (tube + cap-chamber oil),
    ``tube_mass_rod_side`` over the overlap (tube + annulus oil),
    ``rod_mass_per_length`` on the rod.  Compressive load path for K_g: the rod
    carries P from pin to piston; the cap-chamber pressure makes the tube carry an
    effective compression P over [0, x_p] (seed 000 §2.2.2: "the cylinder internal
    pressure replaces the axial load acting on the wall"); the tube over the
    overlap (rod-end chamber, unpressurised when pushing) carries none.

    Source: seed 000 §2.3.2 (Reference 5: wall and rod as beams interacting at the
    piston and rod-end bearing) and §2.2.2.  ``pin_length`` may be a batch array
    (one geometry per extension); ``elements`` per region (cap side, overlap, rod
    beyond the bearing).  Assumes rigid bearings and pins, small deflections.
    With rigid bearings even a short overlap makes a nearly rigid joint (a relative
    rotation would bend both beams over the bearing spacing); compliant bearing
    films would soften it towards a hinge (k_theta ~ k_bearing s^2 / 2), which is
    not modelled.  The overlap must be at least 1 % of the pin length.
    """
    lp = _batch(pin_length)
    B = lp.size
    lt = np.broadcast_to(_batch(tube_length), (B,))
    lr = np.broadcast_to(_batch(rod_length), (B,))
    xp = lp - lr
    if np.any(xp <= 0):
        raise InputError("rod_length", float(lr[0]), f"must be shorter than the pin-to-pin length ({lp.min():.6g} m)")
    if np.any(lt <= xp):
        raise InputError("tube_length", float(lt[0]),
                         f"must exceed the piston position pin_length - rod_length ({xp.max():.6g} m): the rod needs "
                         "two bearings inside the tube")
    if np.any(lt - xp < 0.01 * lp):
        raise InputError("tube_length", float(lt[0]),
                         f"must leave a bearing overlap (tube_length - piston position) of at least 1 % of the pin "
                         f"length; the smallest is {float((lt - xp).min()):.6g} m")
    if np.any(lt >= lp):
        raise InputError("tube_length", float(lt[0]), f"must be shorter than the pin-to-pin length ({lp.min():.6g} m)")
    na, nb, nc = elements
    mesh = _Mesh(B)
    # tube
    node = mesh.node()
    mesh.fixed.add(node[0])
    mesh.add_nodes("tube", node, np.zeros(B))
    tube_nodes_b = []
    for i in range(na):
        nxt = mesh.node()
        mesh.add_element("tube", node, nxt, xp * i / na, xp * (i + 1) / na, tube_flexural_rigidity, tube_mass_cap_side, 1.0)
        node = nxt
        mesh.add_nodes("tube", node, xp * (i + 1) / na)
    piston_w = node[0]
    for i in range(nb):
        nxt = mesh.node()
        x1, x2 = xp + (lt - xp) * i / nb, xp + (lt - xp) * (i + 1) / nb
        mesh.add_element("tube", node, nxt, x1, x2, tube_flexural_rigidity, tube_mass_rod_side, 0.0)
        node = nxt
        tube_nodes_b.append(node)
        mesh.add_nodes("tube", node, x2)
    bearing_w = node[0]
    # rod: first node shares the lateral DOF of the tube at the piston bearing
    node = [piston_w, mesh.dof()]
    mesh.add_nodes("rod", node, xp.copy())
    for i in range(nb):
        x1, x2 = xp + (lt - xp) * i / nb, xp + (lt - xp) * (i + 1) / nb
        nxt = [bearing_w, mesh.dof()] if i == nb - 1 else mesh.node()
        mesh.add_element("rod", node, nxt, x1, x2, rod_flexural_rigidity, rod_mass_per_length, 1.0)
        node = nxt
        mesh.add_nodes("rod", node, x2)
    for i in range(nc):
        x1, x2 = lt + (lp - lt) * i / nc, lt + (lp - lt) * (i + 1) / nc
        nxt = mesh.node()
        mesh.add_element("rod", node, nxt, x1, x2, rod_flexural_rigidity, rod_mass_per_length, 1.0)
        node = nxt
        mesh.add_nodes("rod", node, x2)
    mesh.fixed.add(node[0])
    return mesh.build()


# ---------------------------------------------------------------------------
# Solutions
# ---------------------------------------------------------------------------


def _shapes(model: BeamModel, b: int, vec: np.ndarray) -> dict:
    """Lateral displacement of each beam's nodes from a free-DOF vector."""
    out = {}
    for name, (x, wi, _ti) in model.beams.items():
        w = np.where(wi >= 0, vec[np.maximum(wi, 0)], 0.0)
        out[name] = (x[b], w)
    return out


def natural_modes(model: BeamModel, count: int = 3):
    """Lowest ``count`` lateral natural frequencies (Hz, shape (B, count)) and mode
    shapes (list over the batch of lists over modes of {beam: (x, w)}, each mode
    scaled to max |w| = 1) from K phi = omega^2 M phi (scipy.linalg.eigh, the
    generalized symmetric-definite problem)."""
    from scipy import linalg  # lazily: scipy.linalg costs ~0.1-0.2 s of every CLI start

    n = model.K.shape[1]
    count = min(count, n)
    freqs = np.empty((model.batch, count))
    shapes = []
    for b in range(model.batch):
        try:
            lam, vec = linalg.eigh(model.K[b], model.M[b], subset_by_index=[0, count - 1])
        except linalg.LinAlgError:
            raise CalculationError("beam modes: the mass matrix is singular (a region without mass?) or the "
                                   "stiffness is ill-conditioned") from None
        freqs[b] = np.sqrt(np.maximum(lam, 0.0)) / TWO_PI
        modes = []
        for j in range(count):
            sh = _shapes(model, b, vec[:, j])
            w_all = np.concatenate([w for _, w in sh.values()])
            peak = w_all[np.argmax(np.abs(w_all))] or 1.0  # largest |w| scaled to +1
            modes.append({k: (x, w / peak) for k, (x, w) in sh.items()})
        shapes.append(modes)
    return freqs, shapes


def elastic_critical_load(model: BeamModel) -> np.ndarray:
    """Lowest elastic critical load of each geometry, from K phi = P K_g phi.

    Solved as K_g phi = mu K phi (K positive definite, K_g semidefinite where some
    elements carry no axial force), P_cr = 1 / mu_max.  Source: Timoshenko & Gere
    §2.10 (stepped column); Przemieniecki §15.2 (linearised stability)."""
    from scipy import linalg  # lazily: scipy.linalg costs ~0.1-0.2 s of every CLI start

    n = model.K.shape[1]
    out = np.empty(model.batch)
    for b in range(model.batch):
        mu = linalg.eigh(model.Kg[b], model.K[b], eigvals_only=True, subset_by_index=[n - 1, n - 1])[0]
        if mu <= 0:
            raise CalculationError("beam model: no compressive member, no critical load")
        out[b] = 1.0 / mu
    return out


@dataclass
class InitialShape:
    """Stress-free, piecewise-linear initial shape: element slopes (B, ne) and
    the values at each beam's nodes {beam: (B, nn)}."""

    slopes: np.ndarray
    nodal: dict


def kinked_initial_shape(model: BeamModel, interface, offset) -> InitialShape:
    """Initial shape of a column crooked by a kink: a straight line from each pin,
    meeting with lateral ``offset`` at x = ``interface`` (seed 000 §2.2.2: the
    crookedness angle theta at the interface, theta = offset L / (a b), a and b
    the distances of the interface from the pins; the seed's y_i = 0.030 in).

    In a stepped chain the elements left of the interface lie on the first line,
    the others on the second.  In the actuator beam the tube lies on the line
    through the cap pin and the rod on the line through the rod pin, all along;
    where they overlap the two lines differ by theta times the distance from the
    interface, which the bearing clearances take up (the ties act on the elastic
    deflection only).
    """
    B = model.batch
    xi = np.broadcast_to(_batch(interface), (B,))
    L = np.max(model.element_x[..., 1], axis=1)
    if np.any(xi <= 0) or np.any(xi >= L):
        raise InputError("interface", float(xi[0]), f"must lie between the pins (0, {L.min():.6g} m)")
    two_beams = set(model.beams) == {"tube", "rod"}
    mid = model.element_x.mean(axis=-1)
    if two_beams:
        first = np.array([bn == "tube" for bn in model.element_beam])[None, :] & np.ones((B, 1), bool)
    else:
        first = mid < xi[:, None]
    up, down = (offset / xi)[:, None], (-offset / (L - xi))[:, None]
    slopes = np.where(first, up, down)
    nodal = {}
    for name, (x, _wi, _ti) in model.beams.items():
        left = offset * x / xi[:, None]
        right = offset * (L[:, None] - x) / (L - xi)[:, None]
        if two_beams:
            nodal[name] = left if name == "tube" else right
        else:
            nodal[name] = np.where(x <= xi[:, None], left, right)
    return InitialShape(slopes, nodal)


def polygonal_initial_shape(model: BeamModel, shape) -> InitialShape:
    """Initial shape w0 = ``shape(x)`` (vectorised callable, zero at the pins)
    taken as the polygon through the nodes: element slopes are the chords.  A
    half-sine ``a sin(pi x / L)`` gives the textbook amplification
    a / (1 - P/P_cr) of a uniform column as the mesh is refined (Timoshenko &
    Gere §1.12)."""
    slopes = (shape(model.element_x[..., 1]) - shape(model.element_x[..., 0])) / model.element_length
    return InitialShape(np.asarray(slopes, dtype=float),
                        {name: np.asarray(shape(x), dtype=float) for name, (x, _w, _t) in model.beams.items()})


def crookedness_response(model: BeamModel, load, initial: InitialShape):
    """Deflection and bending moment of the crooked column under compressive ``load``.

    With the stress-free shape w0 piecewise linear (slope s_e in element e) the
    total deflection w = w0 + v makes the potential
    U = 1/2 int EI v''^2 - P/2 int a (w'^2 - w0'^2) stationary for
    (K - P K_g) v = P f, f_e = a_e s_e (-1, 0, 1, 0) (which is K_g,e applied to
    the element's nodal values and slopes of w0).  The bending moment is EI v''
    (w0'' = 0 inside the elements), taken at the element ends.  Source: seed 000
    §2.2.2 (the stepped-column equations with the crookedness angle at the
    interface); Timoshenko & Gere §1.12 (initially curved bars).

    ``load`` may be a scalar or (B,).  Returns (shapes: list over the batch of
    {beam: (x, v, w0)}, max |w0 + v| (B,), max |M| per beam {beam: (B,)}).
    """
    from scipy import linalg  # lazily: scipy.linalg costs ~0.1-0.2 s of every CLI start

    P = np.broadcast_to(_batch(load), (model.batch,))
    s = np.asarray(initial.slopes, dtype=float)
    d = model.element_dofs
    mask = d >= 0
    beam_sel = {name: np.array([bn == name for bn in model.element_beam]) for name in model.beams}
    out_shapes, wmax = [], np.empty(model.batch)
    mmax = {name: np.zeros(model.batch) for name in model.beams}
    for b in range(model.batch):
        f = np.zeros(model.K.shape[1])
        fe = (model.element_axial * s[b])[:, None] * np.array([-1.0, 0.0, 1.0, 0.0])[None, :]
        np.add.at(f, d[mask], fe[mask])
        try:
            cho = linalg.cho_factor(model.K[b] - P[b] * model.Kg[b])
        except linalg.LinAlgError:
            raise CalculationError(f"crooked column: load {P[b]:.6g} N is at or above the elastic critical load") from None
        v = linalg.cho_solve(cho, P[b] * f)
        ve = np.where(mask, v[np.maximum(d, 0)], 0.0)  # (ne, 4)
        Le = model.element_length[b]
        # w'' of the Hermite cubic at the element ends (xi = 0 and 1)
        c0 = np.stack([-6 / Le**2, -4 / Le, 6 / Le**2, -2 / Le], axis=-1)
        c1 = np.stack([6 / Le**2, 2 / Le, -6 / Le**2, 4 / Le], axis=-1)
        mom = model.element_ei[b][:, None] * np.stack([(c0 * ve).sum(-1), (c1 * ve).sum(-1)], axis=-1)
        sh, wm = {}, 0.0
        for name, (x, wi, _ti) in model.beams.items():
            mmax[name][b] = np.abs(mom[beam_sel[name]]).max()
            vv = np.where(wi >= 0, v[np.maximum(wi, 0)], 0.0)
            w0 = initial.nodal[name][b]
            sh[name] = (x[b], vv, w0)
            wm = max(wm, float(np.abs(vv + w0).max()))
        wmax[b] = wm
        out_shapes.append(sh)
    return out_shapes, wmax, mmax


# ---------------------------------------------------------------------------
# Convenience front ends
# ---------------------------------------------------------------------------


def stepped_beam_modes(lengths, flexural_rigidity, mass_per_length, *, count: int = 3, joint_stiffness=None,
                       elements_per_segment: int = 24):
    """Lateral natural frequencies (Hz, (B, count)) and mode shapes of a
    pinned-pinned stepped beam (see :func:`stepped_beam`; Euler-Bernoulli, consistent
    mass, no axial load).  Source: seed 000 §2.3.2 (beam vibration of the
    cylinders); Clough & Penzien, Dynamics of Structures, ch. 18."""
    return natural_modes(stepped_beam(lengths, flexural_rigidity, mass_per_length, joint_stiffness=joint_stiffness,
                                      elements_per_segment=elements_per_segment), count)


def modes_versus_extension(pin_lengths, tube_length, rod_length, tube_flexural_rigidity, tube_mass_cap_side,
                           tube_mass_rod_side, rod_flexural_rigidity, rod_mass_per_length, *, count: int = 3,
                           elements: tuple[int, int, int] = (16, 6, 16)):
    """Lateral natural frequencies (Hz, (len(pin_lengths), count)) and mode shapes of
    the actuator beam (:func:`actuator_beam`) at each pin-to-pin length, retracted
    to extended.  Source: seed 000 §2.3.2 (lateral cylinder vibration, 14-48 Hz)."""
    model = actuator_beam(pin_lengths, tube_length, rod_length, tube_flexural_rigidity, tube_mass_cap_side,
                          tube_mass_rod_side, rod_flexural_rigidity, rod_mass_per_length, elements=elements)
    return natural_modes(model, count)


def axial_frequency(oil_stiffness, rod_axial_stiffness, moving_mass):
    """Axial (oil-column) natural frequency of the actuator's moving part: the
    piston and rod as a rigid mass on the oil column in series with the rod's
    own axial stiffness, f = sqrt(k_s / m) / 2 pi, 1/k_s = 1/k_oil + 1/k_rod.

    Source: seed 000 §2.3.2 (Reference 5 models the oil column as a truss of the
    oil-spring stiffness) and eqs. 2.27-2.29 for k_oil.  Assumes rigid pins and
    tube, the rod mass lumped (rigid-body motion on the far softer oil spring).
    Vectorises.
    """
    k = 1.0 / (1.0 / np.asarray(oil_stiffness, dtype=float) + 1.0 / np.asarray(rod_axial_stiffness, dtype=float))
    f = np.sqrt(k / np.asarray(moving_mass, dtype=float)) / TWO_PI
    return float(f) if np.ndim(f) == 0 else f


# ---------------------------------------------------------------------------
# Registered calcs
# ---------------------------------------------------------------------------

_GEOMETRY = [
    Q("tube_length", "m", doc="cap pin to rod-end bearing (cylinder tube with its heads)"),
    Q("rod_length", "m", doc="piston to rod pin"),
    Q("tube_outside_diameter", "m", doc="cylinder tube outside diameter"),
    Q("bore", "m", doc="cylinder bore"),
    Q("rod_outside_diameter", "m", doc="piston rod outside diameter"),
    Q("rod_inside_diameter", "m", default=0.0, doc="piston rod bore (0 for a solid rod)"),
    Q("tube_modulus", "Pa", doc="tube Young's modulus"),
    Q("rod_modulus", "Pa", doc="rod Young's modulus"),
]


def _sections(tube_outside_diameter, bore, rod_outside_diameter, rod_inside_diameter, tube_modulus, rod_modulus):
    if not 0.0 < bore < tube_outside_diameter:
        raise InputError("bore", bore, f"must be positive and below tube_outside_diameter ({tube_outside_diameter} m)")
    if not 0.0 < rod_outside_diameter < bore:
        raise InputError("rod_outside_diameter", rod_outside_diameter, f"must be positive and below the bore ({bore} m)")
    if not 0.0 <= rod_inside_diameter < rod_outside_diameter:
        raise InputError("rod_inside_diameter", rod_inside_diameter,
                         f"must be in [0, rod_outside_diameter = {rod_outside_diameter} m)")
    return (tube_modulus * tube_moment_of_inertia(tube_outside_diameter, bore),
            rod_modulus * tube_moment_of_inertia(rod_outside_diameter, rod_inside_diameter))


@calc(
    "stepped_column",
    title="Actuator as a stepped column: FE critical load and the crookedness bending moment",
    source=f"{_SEED} §2.2.2 (stepped continuous column with initial crookedness); Timoshenko & Gere §1.12, §2.10",
    params=[
        Q("pin_length", "m", doc="pin-to-pin length of the checked position (fully extended)"),
        *_GEOMETRY,
        Q("rod_yield_strength", "Pa", doc="rod yield strength S_y (Johnson range and the stress check)"),
        Q("load", "N", doc="compressive load P between the pins"),
        Q("initial_deflection", "m", default=0.0,
          doc="lateral offset of the kink at the interface (seed: 0.030 in initial crookedness)"),
        I("elements", default=16, doc="elements per region (cap side, overlap, rod beyond the bearing)"),
    ],
    outputs=[
        O("column.piston_position", "m", doc="pin_length - rod_length: the piston bearing from the cap pin"),
        O("column.bearing_overlap", "m", doc="tube_length - piston_position: piston to rod-end bearing"),
        O("column.elastic_critical_load", "N", doc="lowest P of K phi = P K_g phi"),
        O("column.effective_length", "m", doc="pi sqrt(EI_rod / P_cr): the rod-only Euler column of the same P_cr"),
        O("column.effective_slenderness", "", doc="effective_length / r_rod"),
        O("column.method", "text", doc="'euler' or 'johnson' on the effective slenderness"),
        O("column.critical_load", "N", doc="Euler/Johnson (seed eqs. 2.1-2.3) at the effective slenderness"),
        O("column.safety_factor", "", doc="critical_load / load"),
        O("column.amplification", "", doc="max deflection with load / initial offset (1 with no crookedness)"),
        O("column.amplification_sine", "", doc="1 / (1 - P / P_cr): the half-sine imperfection value"),
        O("column.max_deflection", "m", doc="largest total lateral deflection w0 + v"),
        O("column.max_bending_moment", "N*m", doc="largest EI v'' over tube and rod"),
        O("column.tube_bending_moment", "N*m"),
        O("column.tube_bending_stress", "Pa", doc="tube_bending_moment / Z_tube (seed: P y_i / Z_c)"),
        O("column.rod_bending_moment", "N*m"),
        O("column.rod_combined_stress", "Pa", doc="P / A_rod + M_rod / Z_rod"),
        O("column.rod_safety_factor_yield", "", doc="S_y / rod_combined_stress"),
    ],
)
def stepped_column(pin_length, tube_length, rod_length, tube_outside_diameter, bore, rod_outside_diameter,
                   rod_inside_diameter, tube_modulus, rod_modulus, rod_yield_strength, load, initial_deflection,
                   elements) -> dict:
    if load <= 0:
        raise InputError("load", load, "must be a positive compressive load")
    if elements < 2:
        raise InputError("elements", elements, "must be at least 2")
    ei_t, ei_r = _sections(tube_outside_diameter, bore, rod_outside_diameter, rod_inside_diameter, tube_modulus, rod_modulus)
    model = actuator_beam(pin_length, tube_length, rod_length, ei_t, 1.0, 1.0, ei_r, 1.0,
                          elements=(elements, max(2, elements // 2), elements))
    p_cr = float(elastic_critical_load(model)[0])
    a_r = tube_area(rod_outside_diameter, rod_inside_diameter)
    r_r = math.sqrt(tube_moment_of_inertia(rod_outside_diameter, rod_inside_diameter) / a_r)
    le = math.pi * math.sqrt(ei_r / p_cr)
    sl = le / r_r
    s1 = transition_slenderness(rod_modulus, rod_yield_strength)
    f_cr = float(column_critical_stress(sl, rod_modulus, rod_yield_strength)) * a_r
    if f_cr <= 0:
        raise CalculationError(f"stepped_column: non-positive critical load {f_cr} N")
    xp = pin_length - rod_length
    buckled = load >= p_cr  # no equilibrium with the crookedness: the column has buckled
    if buckled:
        wm = mt = mr = amp = None
    elif initial_deflection > 0:
        xi = 0.5 * (xp + tube_length)  # kink at mid-overlap (between the two bearings)
        shape = kinked_initial_shape(model, xi, initial_deflection)
        _, wmax, mmax = crookedness_response(model, load, shape)
        wm, mt, mr = float(wmax[0]), float(mmax["tube"][0]), float(mmax["rod"][0])
        amp = wm / initial_deflection
    else:
        wm = mt = mr = 0.0
        amp = 1.0
    z_r = tube_section_modulus(rod_outside_diameter, rod_inside_diameter)
    s_rod = load / a_r + mr / z_r if not buckled else None
    return {
        "column.piston_position": xp,
        "column.bearing_overlap": tube_length - xp,
        "column.elastic_critical_load": p_cr,
        "column.effective_length": le,
        "column.effective_slenderness": sl,
        "column.method": "euler" if sl > s1 else "johnson",
        "column.critical_load": f_cr,
        "column.safety_factor": f_cr / load,
        "column.amplification": amp,
        "column.amplification_sine": 1.0 / (1.0 - load / p_cr) if not buckled else None,
        "column.max_deflection": wm,
        "column.max_bending_moment": max(mt, mr) if not buckled else None,
        "column.tube_bending_moment": mt,
        "column.tube_bending_stress": mt / tube_section_modulus(tube_outside_diameter, bore) if not buckled else None,
        "column.rod_bending_moment": mr,
        "column.rod_combined_stress": s_rod,
        "column.rod_safety_factor_yield": rod_yield_strength / s_rod if not buckled else None,
    }


@calc(
    "lateral_modes",
    title="Lateral (beam) natural frequencies of the actuator over its extension; axial oil-column mode",
    source=f"{_SEED} §2.3.2 'Mechanical Modes' (lateral cylinder vibration 14-48 Hz); §2.3.3 eqs. 2.27-2.29",
    params=[
        Q("pin_length_retracted", "m", doc="pin-to-pin length fully retracted"),
        Q("pin_length_neutral", "m", doc="pin-to-pin length at neutral"),
        Q("pin_length_extended", "m", doc="pin-to-pin length fully extended"),
        *_GEOMETRY,
        Q("tube_mass", "kg", doc="mass of the cylinder tube with its heads, spread over tube_length"),
        Q("rod_mass", "kg", doc="mass of the piston rod (with the piston), spread over rod_length"),
        Q("oil_density", "kg/m**3", doc="oil density (oil inside the tube moves with it laterally)"),
        Q("bulk_modulus", "Pa", doc="effective oil bulk modulus"),
        Q("stroke", "m", doc="net stroke"),
        Q("cap_end_line_volume", "m**3", default=0.0, doc="line / dead volume on the cap side"),
        Q("rod_end_line_volume", "m**3", default=0.0, doc="line / dead volume on the rod side"),
        Q("load_mass", "kg", default=0.0, doc="mass carried at the rod pin, for the loaded axial mode"),
        I("curve_points", default=9, doc="extensions in the frequency curve"),
    ],
    outputs=[
        O("beam.first_lateral_frequency_retracted", "Hz"),
        O("beam.first_lateral_frequency_neutral", "Hz"),
        O("beam.first_lateral_frequency_extended", "Hz"),
        O("beam.second_lateral_frequency_extended", "Hz"),
        O("beam.second_lateral_frequency_retracted", "Hz"),
        O("beam.lateral_frequency_min", "Hz", doc="lowest first-mode frequency over the extension"),
        O("beam.lateral_frequency_max", "Hz", doc="highest first-mode frequency over the extension"),
        O("beam.oil_stiffness_neutral", "N/m", doc="blocked-port oil column at neutral (calcs.stiffness)"),
        O("beam.rod_axial_stiffness", "N/m", doc="E A_rod / rod_length"),
        O("beam.axial_frequency_neutral", "Hz", doc="rod + piston on the oil column in series with the rod, no load"),
        O("beam.axial_frequency_neutral_loaded", "Hz", doc="the same with load_mass added at the rod pin"),
        O("beam.pin_length_curve", "m", doc="pin-to-pin lengths of the curve (list)"),
        O("beam.first_lateral_frequency_curve", "Hz", doc="first lateral frequency at each length (list)"),
    ],
)
def lateral_modes(pin_length_retracted, pin_length_neutral, pin_length_extended, tube_length, rod_length,
                  tube_outside_diameter, bore, rod_outside_diameter, rod_inside_diameter, tube_modulus, rod_modulus,
                  tube_mass, rod_mass, oil_density, bulk_modulus, stroke, cap_end_line_volume, rod_end_line_volume,
                  load_mass, curve_points) -> dict:
    if not pin_length_retracted < pin_length_neutral < pin_length_extended:
        raise InputError("pin_length_neutral", pin_length_neutral,
                         "must lie strictly between pin_length_retracted and pin_length_extended")
    if curve_points < 2:
        raise InputError("curve_points", curve_points, "must be at least 2")
    for nm, v in (("tube_mass", tube_mass), ("rod_mass", rod_mass), ("oil_density", oil_density)):
        if v < 0:
            raise InputError(nm, v, "must not be negative")
    ei_t, ei_r = _sections(tube_outside_diameter, bore, rod_outside_diameter, rod_inside_diameter, tube_modulus, rod_modulus)
    a_bore = math.pi / 4 * bore**2
    a_ann = a_bore - math.pi / 4 * rod_outside_diameter**2
    m_cap = tube_mass / tube_length + oil_density * a_bore
    m_rodside = tube_mass / tube_length + oil_density * a_ann
    m_rod = rod_mass / rod_length
    lengths = np.unique(np.concatenate([np.linspace(pin_length_retracted, pin_length_extended, curve_points),
                                        [pin_length_neutral]]))
    f, _ = modes_versus_extension(lengths, tube_length, rod_length, ei_t, m_cap, m_rodside, ei_r, m_rod, count=2)
    i_n = int(np.argmin(np.abs(lengths - pin_length_neutral)))
    # piston position from the cap end of the stroke, proportional to the extension
    x_n = stroke * (pin_length_neutral - pin_length_retracted) / (pin_length_extended - pin_length_retracted)
    k_oil = float(oil_column_stiffness(x_n, bulk_modulus, a_bore, a_ann, stroke, cap_end_line_volume, rod_end_line_volume))
    k_rod = rod_modulus * tube_area(rod_outside_diameter, rod_inside_diameter) / rod_length
    if rod_mass <= 0:
        raise InputError("rod_mass", rod_mass, "must be positive for the axial mode")
    return {
        "beam.first_lateral_frequency_retracted": float(f[0, 0]),
        "beam.first_lateral_frequency_neutral": float(f[i_n, 0]),
        "beam.first_lateral_frequency_extended": float(f[-1, 0]),
        "beam.second_lateral_frequency_extended": float(f[-1, 1]),
        "beam.second_lateral_frequency_retracted": float(f[0, 1]),
        "beam.lateral_frequency_min": float(f[:, 0].min()),
        "beam.lateral_frequency_max": float(f[:, 0].max()),
        "beam.oil_stiffness_neutral": k_oil,
        "beam.rod_axial_stiffness": k_rod,
        "beam.axial_frequency_neutral": axial_frequency(k_oil, k_rod, rod_mass),
        "beam.axial_frequency_neutral_loaded": axial_frequency(k_oil, k_rod, rod_mass + load_mass),
        "beam.pin_length_curve": [float(v) for v in lengths],
        "beam.first_lateral_frequency_curve": [float(v) for v in f[:, 0]],
    }
