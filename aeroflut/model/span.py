"""The operator of any wing, from one entry point (`operator_factory`), and that of a
span-varying wing: a chain of pieces (docs/theory.md sections 5.5 and 5.7).

`operator_factory` is the one place that asks what kind of wing it has: the uniform
clamped cantilever is one exact ``expm`` (`Cantilever`, on `operator.OperatorFactory`),
every other wing a chain (`SpanFactory`). Both give the operator ``A(p) = A0 + p A1`` for
load rows on their nodes, and those rows: the inertia (`mass_rows`) and the sectional
loads a local aerodynamic theory gives for their strips (`static_rows`, `aero_rows`), so
that no solver branches on the kind of wing.

A wing with segments, stores or root springs (`Wing.uniform` False) is solved exactly as
the uniform one, piece by piece (`aeroflut.numerics.piecewise`):

* every **uniform segment** is one CONSTANT piece: the exact ``expm`` of its own
  operator ``A(p) = A0 + p A1``, built by `operator.OperatorFactory` from its section;
* a **varying segment** (inputs linear along it) is a variable-coefficient ODE: a chain
  of MAGNUS steps, each with the operator of the sections at its three Gauss nodes (the
  sixth-order Magnus exponent, error ~ N^-6 in the number of steps N). N is chosen per
  segment from an estimate of the transfer's error by step doubling (`_steps`), so that
  the relative error of the segment's transfer at the probe frequency is below
  `TAPER_RTOL`;
* a **store** is a POINT transfer at its station: its inertia jumps the shear force and
  the torque, ``[N, T](y+) - [N, T](y-) = -p Ms @ [h, theta]`` (`operator.inertia_rows`,
  p as for the wing's own inertia: omega^2 in vacuo, omega^2/(1 + i g) in flutter, no
  term in the static problems), and its rotary inertia in bending the bending moment,
  ``M_b(y+) - M_b(y-) = -p J_b psi`` (`SpanFactory.rotary`, added by ``rotary=True``
  with the inertia rows); a segment is split at an interior store;
* the **root springs** change the admissible root states (`operator.root_states`).

Every section uses the wing's one state scale S (its top-level section), so the state
``Y = [h, theta, psi, phi | N, T, M_b, B_w]`` is continuous at junctions as it is: the
displacements and rotations of the reference axis, the shear force, torque and bending
moment by equilibrium of a slice, and, with warping restraint, the warping ``phi`` and
the bimoment ``B_w`` (the warping displacement of a continuous thin-walled section is
continuous, and the bimoment is its conjugate force; a clamped root keeps phi = 0).
The elastic axis is straight and common to all segments; each section's ``a = x0/b``
places its chord about it, and its strips load it with their own chord and axis
(reduced frequency ``k b_local / b``, b the wing's reference semichord).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..caches import SPAN_FACTORY
from ..errors import ConfigError
from ..numerics.piecewise import (
    CONSTANT,
    MAGNUS,
    MAGNUS_NODES,
    MAGNUS_WEIGHTS,
    POINT,
    Layout,
    transfer,
)
from ..numerics.stiff import rate as pair_rate
from .operator import (
    Operator,
    OperatorFactory,
    inertia_rows,
    mass_rows,
    root_states,
    section_factory,
    state_scale,
    uniform_factory,
)
from .pieces import STATION_RTOL, stations
from .wing import PROBE_MODES, Store, Wing

#: relative error allowed in the transfer of a varying segment, estimated at the probe
#: frequency (`_probe`) by step doubling [-]
TAPER_RTOL = 1e-7
#: Magnus steps per varying segment: the first pair of the doubling, and the most [-]
STEPS_START = 2
STEPS_MAX = 256
#: largest rate l (GJ/EGamma)^(1/2) of the warping pair (`numerics.stiff`) of a wing with
#: warping restraint that a chain takes: its pieces do not split the pair off yet, and
#: their ordinary bases lose the slow spectrum beyond (on the Goland wing in 2 or 6 equal
#: segments: frequencies exact and divergence to 1e-7 at 6e4, both wrong at 6e5) [-]
PAIR_RATE_MAX = 1e5
#: the fewest Magnus steps of a varying (part of a) segment whose own strip aerodynamics
#: (c_l_alpha, a_c) vary along it: the step doubling probes the transfer in vacuo, which
#: does not see them (half the Goland wing with c_l_alpha from 2 pi to pi and a_c from
#: -0.5 to -0.3: divergence and flutter to 4e-6 with 2 steps, 1e-9 with 8) [-]
AERO_STEPS_MIN = 8


@dataclass(frozen=True)
class Node:
    """One node matrix of the chain: a section (or a store) and its weight.

    section : the local section (a uniform `Wing`), or the `Store` of a POINT piece
    weight : the length it stands for in eta (a piece or a Magnus step), 1/l for a store
    factory : the section's `operator.OperatorFactory` on the wing's state scale
    rows : its inertia rows (2, 4) (`operator.mass_rows`, `operator.inertia_rows` of a
        store), formed once (the step doubling's probe, then `SpanFactory.mass_rows`)
    """

    section: Wing | Store
    weight: float
    factory: OperatorFactory | None = None
    rows: np.ndarray | None = field(default=None, compare=False, repr=False)

    def mass_rows(self) -> np.ndarray:
        """The node's inertia rows (2, 4) (``rows`` where formed already)."""
        if self.rows is not None:
            return self.rows
        s = self.section
        if isinstance(s, Store):
            return inertia_rows(s.mass, s.static_moment, s.axis_inertia)
        return mass_rows(s)


class SpanFactory:
    """``A(p) = A0 + p A1`` of a span-varying wing for any load rows (module docstring).

    The pieces, their node sections and the structural node matrices are built once; the
    load rows of every node (``rows`` (..., M, 2, 4)) enter A1 linearly, as in
    `operator.OperatorFactory`: ``A1_node = weight E @ rows_node @ observe_node``.
    """

    #: no stiff pair to split off (`operator.OperatorFactory.stiff`): a chain refuses one
    stiff = None

    def __init__(self, wing: Wing, *, rtol: float = TAPER_RTOL, steps: int | None = None,
                 n_modes: int = PROBE_MODES):
        """rtol : `TAPER_RTOL` of the varying segments' steps; steps : instead, this many
        Magnus steps on every varying piece (convergence studies); n_modes : the modes
        whose frequencies the steps must resolve (`_probe`)."""
        self.wing = wing
        self.n_modes = n_modes
        S = state_scale(wing)
        self.scale = S
        kinds, ends, nodes = _pieces(wing, S, rtol, steps, n_modes)
        self.nodes = nodes
        n = len(S)
        nd = n // 2
        A0, observe = [], []
        last = None
        for node in nodes:
            if isinstance(node.section, Store):
                A0.append(np.zeros((n, n)))
                observe.append(last.observe if last is not None else None)
                continue
            last = node.factory or section_factory(node.section, S)
            if last.stiff is not None and pair_rate(last.A0, last.stiff) > PAIR_RATE_MAX:
                raise ConfigError(
                    "structure.beam.EGamma", node.section.stiffness.warping_stiffness,
                    "too small for a span-varying wing with warping restraint (its boundary "
                    f"layer l (GJ/EGamma)^(1/2) exceeds {PAIR_RATE_MAX:g}): a uniform wing, or "
                    "warping: free")
            A0.append(node.weight * last.A0)
            observe.append(last.observe)
        first = next(o for o in observe if o is not None)  # a store at the root
        observe = [first if o is None else o for o in observe]
        self.A0 = np.array(A0)
        self.observe = np.array(observe)
        self.weight = np.array([node.weight for node in nodes])
        self.E = last.E
        self.n_disp = nd
        # a store's rotary inertia in bending: M_b~ jumps by -p J_b psi S_psi / S_Mb
        self.rotary = np.zeros((len(nodes), n, n))
        for i, node in enumerate(nodes):
            if isinstance(node.section, Store) and node.section.bending_inertia:
                self.rotary[i, nd + 2, 2] = -node.section.bending_inertia * S[2] / S[nd + 2]
        self.layout = Layout(kinds=kinds, ends=ends, root=root_states(wing, S),
                             tip=np.arange(nd, n))
        self._sections = [i for i, node in enumerate(nodes) if not isinstance(node.section,
                                                                              Store)]
        # the nodes' inertia rows and strip data, formed once: every sweep point asks for
        # them several times (in vacuo, flutter at every k, the modal model)
        self._mass_rows = np.array([node.mass_rows() for node in nodes])
        self._mass_rows.setflags(write=False)
        #: `strip_data` (M, 4) of every node, a store's (0, 0, NaN, NaN): it carries no load
        self.strips = np.array([NO_STRIP if isinstance(node.section, Store)
                                else strip_data(node.section) for node in nodes])
        self.strips.setflags(write=False)
        self._section_strips = self.strips[self._sections]  # (sections, 4)
        self._section_strips.setflags(write=False)

    def __call__(self, rows: np.ndarray, rotary: bool = False) -> Operator:
        """The operator for load rows (M, 2, 4) of the nodes (`mass_rows`, ...); rotary:
        with the stores' rotary inertia in bending (with the inertia rows: in vacuo,
        flutter; never with static loads)."""
        return Operator(A0=self.A0, A1=self.p_term(rows, rotary), n_disp=self.n_disp,
                        scale=self.scale, observe=self.observe, layout=self.layout)

    def p_term(self, rows: np.ndarray, rotary: bool = False) -> np.ndarray:
        """``A1`` (..., M, n, n) of the nodes for load rows (..., M, 2, 4), with the stores'
        rotary inertia (`rotary`, per unit p) if ``rotary``."""
        A1 = self.weight[:, None, None] * (self.E @ rows @ self.observe)
        return A1 + self.rotary if rotary and self.rotary.any() else A1

    def quadrature(self) -> np.ndarray:
        """Weights (M,) [m] of ``int_0^l f dy ~ sum_i w_i f(node i)``: a uniform piece's
        node stands for its length, the Gauss nodes of a Magnus step for their Gauss
        weights of the step (exact for polynomials of degree 5 along it), a store for 0."""
        l = self.wing.semispan
        w = np.array([0.0 if isinstance(node.section, Store) else node.weight * l
                      for node in self.nodes])
        for j in np.flatnonzero(self.layout.kinds == MAGNUS):
            i = self.layout.first_node[j]
            w[i:i + 3] *= MAGNUS_WEIGHTS / 2
        return w

    def mass_rows(self) -> np.ndarray:
        """Inertia rows (M, 2, 4) of every node: the sections' (`operator.mass_rows`) and
        the stores' (`operator.inertia_rows` about the elastic axis); read-only, formed
        once (`Node.mass_rows`)."""
        return self._mass_rows

    def static_rows(self, theory) -> np.ndarray:
        """Static strip-load rows (M, 2, 4) per unit q_n of a local aerodynamic theory
        (every section's strip in one batched call, `static_strip_rows`; a store carries
        no load)."""
        rows = np.zeros((len(self.nodes), 2, 4))
        rows[self._sections] = static_strip_rows(theory, self.wing, self._section_strips)
        return rows

    def aero_rows(self, theory, ks: np.ndarray, density: float) -> np.ndarray:
        """Aerodynamic mass rows (len(ks), M, 2, 4) of a local aerodynamic theory at the
        wing's reduced frequencies ks (the theory's harmonic rows of each section at its
        own ``k b_local / b``, in one batched call; zero at the stores); density
        [kg/m^3]."""
        ks = np.asarray(ks, dtype=float)
        sec = self._sections
        b, a, cla, ac = self._section_strips.T  # `strip_data` of every section, formed once
        ratio = b / self.wing.semichord
        k_local = (ks[:, None] * ratio[None, :]).ravel()
        shape = (len(ks), len(sec))
        w = self.wing
        rows = theory.harmonic_rows(k_local, *(np.broadcast_to(v, shape).ravel()
                                               for v in (b, a)), w.sweep, density,
                                    *(np.broadcast_to(v, shape).ravel() for v in (cla, ac)))
        out = np.zeros((len(ks), len(self.nodes), 2, 4), dtype=complex)
        out[:, self._sections] = np.moveaxis(rows.reshape(2, 4, *shape), (0, 1), (2, 3))
        return out


#: `strip_data` of a store's node: no strip
NO_STRIP = (0.0, 0.0, np.nan, np.nan)


def static_strip_rows(theory, wing: Wing, strips: np.ndarray) -> np.ndarray:
    """The static load rows (len(strips), 2, 4) per unit q_n of strips (`strip_data` rows
    (..., 4)) in a local aerodynamic theory, at the wing's sweep, in one batched call:
    each strip's own c_l_alpha and a_c where it has them, the theory's where NaN."""
    b, a, cla, ac = np.asarray(strips, dtype=float).T
    return np.moveaxis(theory.static_rows(b, a, wing.sweep, cla, ac), -1, 0)


def strip_data(section: Wing) -> tuple[float, float, float, float]:
    """What a strip theory reads of a section: (semichord b [m], elastic axis a [-],
    c_l_alpha [1/rad], a_c [-]), the last two NaN where the section has none of its own
    (`model.wing.Wing.strip_aero`)."""
    return (section.semichord, section.elastic_axis, *section.strip_aero)


def _pieces(wing: Wing, S: np.ndarray, rtol: float, steps: int | None, n_modes: int):
    """(kinds, ends, nodes) of the chain, root to tip (module docstring)."""
    l = wing.semispan
    segments = wing.segments or (None,)
    y = stations(wing)
    stores = sorted(wing.stores, key=lambda s: s.at)
    cuts = []  # (segment index, y0, y1) of each piece interval
    for i in range(len(segments)):
        inside = [s.at for s in stores if y[i] + STATION_RTOL * l < s.at
                  < y[i + 1] - STATION_RTOL * l]
        edges = [y[i], *inside, y[i + 1]]
        cuts += [(i, a, b) for a, b in zip(edges[:-1], edges[1:], strict=True)]
    kinds, ends, nodes = [], [0.0], []
    placed = set()

    def put_stores(at: float, last: bool) -> None:
        for j, s in enumerate(stores):
            if j not in placed and (s.at <= at + STATION_RTOL * l or last):
                placed.add(j)
                kinds.append(POINT)
                ends.append(ends[-1])
                nodes.append(Node(s, 1 / l))

    put_stores(0.0, False)
    for n_cut, (i, a, b) in enumerate(cuts):
        seg = segments[i]
        if seg is None or not seg.varying:
            section = wing if seg is None else seg.inboard
            kinds.append(CONSTANT)
            ends.append(b / l)
            nodes.append(Node(section, (b - a) / l))
        else:
            t0, t1 = (a - y[i]) / seg.length, (b - y[i]) / seg.length
            length = (b - a) / l
            chain = (_magnus_nodes(seg, t0, t1, length, steps, S) if steps is not None
                     else _steps(wing, seg, t0, t1, length, S, rtol, n_modes))
            edges = np.linspace(a, b, len(chain) + 1) / l
            for k, step in enumerate(chain):
                kinds.append(MAGNUS)
                ends.append(edges[k + 1])
                nodes += step
        put_stores(b, n_cut == len(cuts) - 1)
    ends[-1] = 1.0
    return np.array(kinds), np.array(ends), nodes


def _magnus_nodes(seg, t0: float, t1: float, length: float, N: int,
                  S: np.ndarray) -> list[list[Node]]:
    """The nodes of N Magnus steps over the fractions [t0, t1] of a varying segment
    (``length`` in eta)."""
    h = (t1 - t0) / N
    steps = []
    for k in range(N):
        sections = [seg.section(t0 + (k + c) * h) for c in MAGNUS_NODES]
        steps.append([Node(s, length / N, section_factory(s, S), mass_rows(s))
                      for s in sections])
    return steps


def _transfer(steps: list[list[Node]], S: np.ndarray, p: float) -> np.ndarray:
    """The in-vacuo transfer of a chain of Magnus steps at ``p = omega^2`` (the probe)."""
    nodes = [node for step in steps for node in step]
    A0, observe = (np.array([getattr(node.factory, k) for node in nodes])
                   for k in ("A0", "observe"))
    rows = np.array([node.mass_rows() for node in nodes])
    weight = np.array([node.weight for node in nodes])
    # every factory on the wing's scale has the same E (`operator.OperatorFactory.p_term`)
    A = weight[:, None, None] * (A0 + p * (nodes[0].factory.E @ rows @ observe))
    layout = Layout(kinds=np.full(len(steps), MAGNUS), ends=np.linspace(0, 1, len(steps) + 1),
                    root=np.eye(len(S)), tip=np.arange(len(S)))
    return transfer(A, layout)


def _steps(wing: Wing, seg, t0: float, t1: float, length: float, S: np.ndarray,
           rtol: float, n_modes: int) -> list[list[Node]]:
    """The Magnus steps of a varying (part of a) segment: the transfers with N and 2N steps
    at the probe frequency differ by ~(1 - 2^-6) of the N-step error; N is doubled until
    the 2N-step error (1/64 of that) is below rtol, then the steps that meet rtol by the
    sixth-order rate are built."""
    p = _probe(wing, n_modes) ** 2
    N = STEPS_START
    if not np.array_equal(seg.inboard.strip_aero, seg.outboard.strip_aero, equal_nan=True):
        N = AERO_STEPS_MIN
    coarse = _magnus_nodes(seg, t0, t1, length, N, S)
    phi = _transfer(coarse, S, p)
    while True:
        fine = _magnus_nodes(seg, t0, t1, length, 2 * N, S)
        phi2 = _transfer(fine, S, p)
        err = np.abs(phi2 - phi).max() / np.abs(phi2).max() * 64 / 63  # of the N steps
        if err <= rtol:
            return coarse
        need = math.ceil(N * (err / rtol) ** (1 / 6))
        if need <= 2 * N or 2 * N >= STEPS_MAX:
            return fine
        if need <= 4 * N:  # a direct build without another doubling
            return _magnus_nodes(seg, t0, t1, length, min(need, STEPS_MAX), S)
        N, coarse, phi = 2 * N, fine, phi2


def _probe(wing: Wing, n: int) -> float:
    """The frequency at which a varying segment's transfer error is estimated [rad/s]: the
    ``n_modes``-th of the uncoupled bending ((i - 1/2) pi)^2 omega_h and torsion
    (i - 1/2) pi omega_t families of the whole wing (`Wing.totals`: its mean stiffness
    and its whole mass and pitch inertia, the stores' included; the branches that
    flutter follows), not of the top-level reference section."""
    totals = wing.totals
    i = np.arange(1, n + 1) - 0.5
    family = np.sort(np.concatenate([(i * np.pi) ** 2 * totals.omega_h,
                                     i * np.pi * totals.omega_t]))
    return float(family[n - 1])


def span_factory(wing: Wing, n_modes: int = PROBE_MODES) -> SpanFactory:
    """`SpanFactory` of the wing for its first ``n_modes`` modes, reused while the same
    wing object is asked again (`caches.SPAN_FACTORY`; wings are frozen, the factory's
    arrays read-only)."""
    factory = SPAN_FACTORY.get(wing)
    if factory is None or factory.n_modes != n_modes:
        factory = SpanFactory(wing, n_modes=n_modes)
        for a in (factory.A0, factory.observe, factory.weight, factory.E, factory.scale,
                  factory.rotary):
            a.setflags(write=False)
        SPAN_FACTORY.put(wing, factory)
    return factory


class Cantilever:
    """The factory of the uniform clamped cantilever with the rows of its one node, as
    `SpanFactory` gives those of its chain: its operator is that of
    `operator.uniform_factory` (the structure, shared while the same wing is asked
    again), its loads those of the wing's own section."""

    #: the uniform clamped cantilever (`operator.Operator.layout`)
    layout = None

    def __init__(self, wing: Wing):
        self.wing = wing
        self.structure = uniform_factory(wing)
        f = self.structure
        self.A0, self.observe, self.E, self.scale = f.A0, f.observe, f.E, f.scale
        self.n_disp, self.stiff = f.n_disp, f.stiff

    def __call__(self, load_rows: np.ndarray, rotary: bool = False) -> Operator:
        """The operator for load rows (2, 4) (`operator.OperatorFactory.__call__`);
        rotary: as `SpanFactory`'s (the uniform cantilever carries no store)."""
        return self.structure(load_rows)

    def p_term(self, load_rows: np.ndarray, rotary: bool = False) -> np.ndarray:
        """``A1`` for load rows (..., 2, 4) (`operator.OperatorFactory.p_term`)."""
        return self.structure.p_term(load_rows)

    def mass_rows(self) -> np.ndarray:
        """Inertia rows (2, 4) of the section (`operator.mass_rows`)."""
        return mass_rows(self.wing)

    def static_rows(self, theory) -> np.ndarray:
        """Static load rows (2, 4) per unit q_n of a local aerodynamic theory
        (`aeroflut.aero.theory.AerodynamicTheory.static_rows`) for the wing's strip."""
        return static_strip_rows(theory, self.wing, np.array([strip_data(self.wing)]))[0]

    def aero_rows(self, theory, ks: np.ndarray, density: float) -> np.ndarray:
        """Aerodynamic mass rows (len(ks), 2, 4) of a local aerodynamic theory
        (`aeroflut.aero.theory.AerodynamicTheory.harmonic_rows`) for the wing's strip at
        the reduced frequencies ks [-]; density [kg/m^3]."""
        w = self.wing
        rows = theory.harmonic_rows(ks, w.semichord, w.elastic_axis, w.sweep, density,
                                    w.lift_slope, w.aerodynamic_center)
        return np.moveaxis(rows, -1, 0)


def operator_factory(wing: Wing, n_modes: int = PROBE_MODES) -> Cantilever | SpanFactory:
    """The operator factory of the wing, whatever its kind (module docstring): a
    `Cantilever` for the uniform clamped cantilever (`Wing.uniform`), else its
    `span_factory`. Both give ``A0``, ``n_disp``, ``scale``, ``observe``, ``layout``,
    ``stiff``, the operator for node rows (``__call__``, ``p_term``; ``rotary=True`` with
    the inertia rows adds the stores' rotary inertia in bending) and the node rows
    (``mass_rows()``, ``static_rows(theory)``, ``aero_rows(theory, ks, density)``);
    n_modes : the modes a chain is built accurate for (`span_factory`)."""
    return Cantilever(wing) if wing.uniform else span_factory(wing, n_modes)
