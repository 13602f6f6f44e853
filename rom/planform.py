"""Wing planforms: the chord (and thickness) along the span of a plate wing whose straight leading edge is the
pitch axis (beyond the paper, whose wing is the rectangle of :class:`rom.params.WingParams`).

A :class:`Planform` is a table: the span R [m], stations xi_i = x_i/R from 0 (root) to 1 (tip), strictly
increasing, the chord c_i > 0 [m] at each (measured from the leading edge, which is straight and carries the
pitch axis), optionally the thickness h_i [m] at each, and optionally a leading-edge spar (:class:`LESpar`).
Between stations the chord and the thickness are linear in x (the table's interpolant is the wing: every integral
below is that of the interpolant, exact to round-off).

A zero chord is not representable: the models' chordwise coordinate is z/c (rom.enriched: zeta = z/c in [-1, 0])
and the strip loads act on chords of finite length. Pointed shapes therefore end at a small chord:
:meth:`Planform.elliptic` at ``min_chord_ratio`` times the root chord, :meth:`Planform.beta` at ``c_min``.

The constructors: :meth:`Planform.rectangle`, :meth:`Planform.taper` (linear taper, tip/root ratio),
:meth:`Planform.elliptic`, :meth:`Planform.beta` (Ellington's beta-distribution planform of given r1, r2),
:meth:`Planform.from_csv` (file format: docs/wings.md); :func:`rom.span.planform_of` is the planform of a WingParams
(:attr:`rom.params.WingParams.planform`, or its rectangle).

Conventions: SI units; non-dimensional radii r_k of the area (Ellington 1984, Phil. Trans. R. Soc. Lond. B 305,
17-40): r_k^k = (1 / (S R^k)) int_0^R c(r) r^k dr.

numpy is imported inside the methods that compute: the class loads without it (``twistwing --help``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from .checks import MAX_WING_SIZE, ParameterError, finite, integer, positive

#: stations of the tables that :meth:`Planform.elliptic` and :meth:`Planform.beta` sample their shapes at
DEFAULT_SHAPE_STATIONS = 201
#: most stations of a table (each is an interval of the composite quadrature)
MAX_STATIONS = 100_000
#: the CSV planform file's columns: required, then optional (docs/wings.md)
CSV_COLUMNS = ("x_over_R", "chord_m")
CSV_OPTIONAL = ("thickness_m",)
#: the CSV thickness file's columns (docs/wings.md): a thickness table h(x/R) for a planform without one
THICKNESS_CSV_COLUMNS = ("x_over_R", "thickness_m")
#: why a zero chord is refused (Planform's docstring)
ZERO_CHORD = ("a zero chord is not representable (the models' chordwise coordinate is z/c and a strip's load acts "
              "on a chord of finite length); end a pointed wing at a small chord")


@dataclass(frozen=True)
class LESpar:
    """A leading-edge spar: a uniform rectangular bar along the straight leading edge (beyond the paper).

    Its width lies in the wing's plane (from the leading edge towards the trailing edge), its thickness normal to
    it. Validated here; the models do not read it yet.
    """

    width: float  # b_s [m], in the wing's plane
    thickness: float  # t_s [m], normal to the wing's plane
    young_modulus: float  # E_s [Pa]
    density: float  # rho_s [kg/m^3]

    def __post_init__(self):
        for name in ("width", "thickness", "young_modulus", "density"):
            positive("LESpar", name, getattr(self, name))
        for name in ("width", "thickness"):
            if getattr(self, name) > MAX_WING_SIZE:
                raise ParameterError(f"LESpar.{name} must be <= {MAX_WING_SIZE:g} m (a wing's spar), got "
                                     f"{getattr(self, name)!r}")

    @property
    def mass_per_length(self) -> float:
        """rho_s b_s t_s [kg/m]."""
        return self.density * self.width * self.thickness

    @property
    def flapwise_bending_stiffness(self) -> float:
        """E_s b_s t_s^3 / 12 [N m^2]: bending out of the wing's plane."""
        return self.young_modulus * self.width * self.thickness ** 3 / 12.0


def _as_floats(owner: str, name: str, values) -> tuple[float, ...]:
    """``values`` as a tuple of finite floats (each checked by rom.checks.finite, named ``name[i]``)."""
    if isinstance(values, (str, bytes)) or not hasattr(values, "__iter__"):
        raise ParameterError(f"{owner}.{name} must be a sequence of numbers, got {values!r}")
    return tuple(finite(owner, f"{name}[{i}]", v) for i, v in enumerate(values))


def check_table(span: float, stations, chords, thickness, where) -> None:
    """Refuse a table the models cannot represent, naming the entry at fault by ``where(column, i)`` (the
    dataclass field or the file's line and column): fewer than 2 stations, a first station not 0 or a last not 1
    (the table must cover root to tip), stations not strictly increasing, a chord <= 0 or beyond MAX_WING_SIZE,
    a thickness <= 0 or not below the span. A thickness above the local chord (the blunt tip of a thick plate) is
    kept: the mass per unit span is still rho c h; whether a plate model can take it is that model's check."""
    n = len(stations)
    if n < 2:
        raise ParameterError(f"{where('x_over_R', 0)}: a planform needs at least 2 stations (root and tip), got {n}")
    if n > MAX_STATIONS:
        raise ParameterError(f"{where('x_over_R', n - 1)}: at most {MAX_STATIONS} stations, got {n}")
    if len(chords) != n or (thickness is not None and len(thickness) != n):
        raise ParameterError(f"{where('chord_m', 0)}: one chord (and thickness) per station: {n} stations, "
                             f"{len(chords)} chords" + ("" if thickness is None else
                                                        f", {len(thickness)} thicknesses"))
    if stations[0] != 0.0:
        raise ParameterError(f"{where('x_over_R', 0)}: the first station must be 0 (the root; the table must cover "
                             f"x/R = 0..1), got {stations[0]!r}")
    if stations[-1] != 1.0:
        raise ParameterError(f"{where('x_over_R', n - 1)}: the last station must be 1 (the tip; the table must "
                             f"cover x/R = 0..1), got {stations[-1]!r}")
    for i in range(1, n):
        if not stations[i] > stations[i - 1]:
            raise ParameterError(f"{where('x_over_R', i)}: the stations must increase strictly, got "
                                 f"{stations[i]!r} after {stations[i - 1]!r}")
    for i, c in enumerate(chords):
        if c <= 0.0:
            raise ParameterError(f"{where('chord_m', i)}: the chord must be > 0, got {c!r}: {ZERO_CHORD}")
        if c > MAX_WING_SIZE:
            raise ParameterError(f"{where('chord_m', i)}: the chord must be <= {MAX_WING_SIZE:g} m (a wing), "
                                 f"got {c!r}")
    if thickness is not None:
        for i, h in enumerate(thickness):
            if h <= 0.0:
                raise ParameterError(f"{where('thickness_m', i)}: the thickness must be > 0, got {h!r}")
            if not h < span:
                raise ParameterError(f"{where('thickness_m', i)}: the thickness must be < the span (a plate: < "
                                     f"{span:g} m here), got {h!r}")


@dataclass(frozen=True)
class Planform:
    """A plate wing's planform: chord (and thickness) at stations along a straight leading edge (the pitch axis),
    linear in between (module docstring). Beyond the paper (its wing is :func:`rom.span.planform_of` a WingParams).

    Sequences given for the tables are stored as tuples of floats.
    """

    span: float  # R [m], root to tip along the leading edge
    stations: tuple  # xi_i = x_i/R [-]: 0 first, 1 last, strictly increasing
    chords: tuple  # c_i [m] > 0 at the stations, from the leading edge to the trailing edge
    thickness: tuple | None = None  # h_i [m] > 0 at the stations (< the span); None: not given
    spar: LESpar | None = None  # the leading-edge spar, if any

    def __post_init__(self):
        span = positive("Planform", "span", self.span)
        if span > MAX_WING_SIZE:
            raise ParameterError(f"Planform.span must be <= {MAX_WING_SIZE:g} (a wing, in metres), got {self.span!r}")
        stations = _as_floats("Planform", "stations", self.stations)
        chords = _as_floats("Planform", "chords", self.chords)
        thickness = None if self.thickness is None else _as_floats("Planform", "thickness", self.thickness)
        field = {"x_over_R": "stations", "chord_m": "chords", "thickness_m": "thickness"}
        check_table(span, stations, chords, thickness, lambda column, i: f"Planform.{field[column]}[{i}]")
        if self.spar is not None and not isinstance(self.spar, LESpar):
            raise ParameterError(f"Planform.spar must be an LESpar or None, got {self.spar!r}")
        object.__setattr__(self, "span", span)
        object.__setattr__(self, "stations", stations)
        object.__setattr__(self, "chords", chords)
        object.__setattr__(self, "thickness", thickness)

    # ------------------------------------------------------------------------------------------------------------
    # constructors
    # ------------------------------------------------------------------------------------------------------------
    @classmethod
    def rectangle(cls, span: float, chord: float, thickness: float | None = None,
                  spar: LESpar | None = None) -> "Planform":
        """The rectangle R x c [m] (the paper's wing); ``thickness`` [m]: a uniform thickness, or None."""
        return cls.taper(span, chord, 1.0, thickness=thickness, spar=spar)

    @classmethod
    def taper(cls, span: float, root_chord: float, ratio: float, thickness: float | None = None,
              spar: LESpar | None = None) -> "Planform":
        """Linear taper c(x) = c_0 (1 - (1 - lambda) x/R): root chord c_0 [m], taper ratio lambda = c_tip/c_0 > 0
        [-] (1: the rectangle; above 1 the chord grows towards the tip). ``thickness`` [m]: uniform, or None."""
        positive("Planform.taper", "ratio", ratio)
        c0 = positive("Planform.taper", "root_chord", root_chord)
        h = None if thickness is None else (positive("Planform.taper", "thickness", thickness),) * 2
        return cls(span, (0.0, 1.0), (c0, c0 * float(ratio)), h, spar)

    @classmethod
    def taper_by_area(cls, span: float, area: float, ratio: float, thickness: float | None = None,
                      spar: LESpar | None = None) -> "Planform":
        """The linear taper of ratio lambda [-] and area S [m^2]: root chord c_0 = 2 S / (R (1 + lambda))."""
        S = positive("Planform.taper_by_area", "area", area)
        lam = positive("Planform.taper_by_area", "ratio", ratio)
        R = positive("Planform.taper_by_area", "span", span)
        return cls.taper(R, 2.0 * S / (R * (1.0 + lam)), lam, thickness, spar)

    @classmethod
    def elliptic(cls, span: float, root_chord: float, min_chord_ratio: float = 0.02,
                 stations: int = DEFAULT_SHAPE_STATIONS, thickness: float | None = None,
                 spar: LESpar | None = None) -> "Planform":
        """The quarter ellipse c(x) = c_0 sqrt(1 - (x/R)^2), ended at the tip by the chord c_min = min_chord_ratio
        c_0 (a zero chord is not representable): c = max(c_0 sqrt(1 - (x/R)^2), c_min), sampled at ``stations``
        stations clustered at the tip (x/R = sin(pi k / (2 (n - 1))), where the ellipse's slope is infinite).

        Its area is pi R c_0 / 4 plus what the minimum chord adds (min_chord_ratio^3 R c_0 / 6 to leading order)
        less what the linear interpolation cuts off (a relative 1e-5 at 201 stations, falling as 1/n^2;
        tests/test_planform.py).
        """
        c0 = positive("Planform.elliptic", "root_chord", root_chord)
        ratio = positive("Planform.elliptic", "min_chord_ratio", min_chord_ratio)
        if not ratio < 1.0:
            raise ParameterError(f"Planform.elliptic.min_chord_ratio must be < 1 (a fraction of the root chord), got "
                                 f"{min_chord_ratio!r}")
        n = integer("Planform.elliptic", "stations", stations, 3, MAX_STATIONS)
        xi = [math.sin(0.5 * math.pi * k / (n - 1)) for k in range(n)]
        xi[-1] = 1.0
        chords = [max(c0 * math.sqrt(max(1.0 - x * x, 0.0)), ratio * c0) for x in xi]
        h = None if thickness is None else (positive("Planform.elliptic", "thickness", thickness),) * n
        return cls(span, tuple(xi), tuple(chords), h, spar)

    @classmethod
    def beta(cls, R: float, S: float, r1: float, r2: float, c_min: float,
             stations: int = DEFAULT_SHAPE_STATIONS, thickness: float | None = None,
             spar: LESpar | None = None) -> "Planform":
        """Ellington's beta-distribution planform (Ellington 1984, Phil. Trans. R. Soc. Lond. B 305, 17-40, the
        beta-function description of wing shape): c(r) = S / (R B(p, q)) rhat^(p-1) (1 - rhat)^(q-1),
        rhat = r/R, of span R [m] and area S [m^2], with the non-dimensional radii of the area r1, r2 [-] giving

            p = r1 (r1 (1 - r1) / (r2^2 - r1^2) - 1),   q = (1 - r1) (r1 (1 - r1) / (r2^2 - r1^2) - 1),

        the beta distribution's parameters by its first two moments (mean r1, mean square r2^2). The chord is
        ended by c_min [m] > 0 where it would fall below (at the root for p > 1, at the tip for q > 1): c =
        max(c(r), c_min). Sampled at ``stations`` stations clustered at both ends (rhat = (1 - cos(pi k/(n-1)))/2).

        Refused: r1 not in (0, 1), r2 not in (r1, sqrt(r1)) (no beta distribution has those moments), p < 1 or
        q < 1 (the chord would be infinite at the root or the tip), c_min not below the largest chord.
        """
        from scipy.special import beta as beta_function

        R = positive("Planform.beta", "R", R)
        S = positive("Planform.beta", "S", S)
        r1 = finite("Planform.beta", "r1", r1)
        r2 = finite("Planform.beta", "r2", r2)
        c_min = positive("Planform.beta", "c_min", c_min)
        if not 0.0 < r1 < 1.0:
            raise ParameterError(f"Planform.beta.r1 must be in (0, 1), got {r1!r}")
        if not r1 < r2 < math.sqrt(r1):
            raise ParameterError(f"Planform.beta.r2 must be in (r1, sqrt(r1)) = ({r1:g}, {math.sqrt(r1):g}) for a "
                                 f"beta distribution of mean r1 and mean square r2^2, got {r2!r}")
        nu = r1 * (1.0 - r1) / (r2 * r2 - r1 * r1) - 1.0
        p, q = r1 * nu, (1.0 - r1) * nu
        if p < 1.0 or q < 1.0:
            end = "root" if p < 1.0 else "tip"
            raise ParameterError(f"Planform.beta: r1={r1!r}, r2={r2!r} give p={p:.4g}, q={q:.4g}; p < 1 or q < 1 "
                                 f"makes the chord infinite at the {end}, which no plate wing has (lower r2 towards "
                                 "r1, or move r1 away from 0 and 1)")
        n = integer("Planform.beta", "stations", stations, 3, MAX_STATIONS)
        scale = S / (R * beta_function(p, q))
        xi = [0.5 * (1.0 - math.cos(math.pi * k / (n - 1))) for k in range(n)]
        xi[0], xi[-1] = 0.0, 1.0
        raw = [scale * x ** (p - 1.0) * (1.0 - x) ** (q - 1.0) for x in xi]
        if not c_min < max(raw):
            raise ParameterError(f"Planform.beta.c_min must be < the largest chord {max(raw):g} m, got {c_min!r}")
        h = None if thickness is None else (positive("Planform.beta", "thickness", thickness),) * n
        return cls(R, tuple(xi), tuple(max(c, c_min) for c in raw), h, spar)

    @classmethod
    def from_csv(cls, path, span: float, spar: LESpar | None = None) -> "Planform":
        """The planform of a CSV file (columns ``x_over_R,chord_m`` and optionally ``thickness_m``, a header row;
        docs/wings.md) and the span R [m]. A bad file is refused with its line and column (ParameterError)."""
        from .io import read_csv_columns

        R = positive("Planform.from_csv", "span", span)
        columns, lines = read_csv_columns(path, "planform file", CSV_COLUMNS, CSV_OPTIONAL)
        names = list(columns)
        check_table(R, columns["x_over_R"], columns["chord_m"], columns.get("thickness_m"),
                    lambda column, i: (f"planform file {str(path)!r}, line {lines[min(i, len(lines) - 1)]}, column "
                                       f"{names.index(column) + 1 if column in names else '?'} ({column})"))
        return cls(R, tuple(columns["x_over_R"]), tuple(columns["chord_m"]),
                   None if "thickness_m" not in columns else tuple(columns["thickness_m"]), spar)

    def with_thickness(self, stations, thickness, where=None) -> "Planform":
        """This planform with the thickness table h_j [m] at the stations xi_j = x_j/R [-] (0 first, 1 last,
        strictly increasing), on the union of both tables' stations: exact, the chord and the thickness each being
        linear between their own stations. ``where(column, j)`` names an entry at fault (default: the arguments)."""
        import numpy as np

        if self.thickness is not None:
            raise ParameterError("Planform.with_thickness: the planform has a thickness table already; a second "
                                 "one would contradict it (give one or the other)")
        xi = _as_floats("Planform.with_thickness", "stations", stations)
        h = _as_floats("Planform.with_thickness", "thickness", thickness)
        field = {"x_over_R": "stations", "thickness_m": "thickness"}
        where = where or (lambda column, j: f"Planform.with_thickness: {field.get(column, column)}[{j}]")
        check_table(self.span, xi, (1.0,) * len(xi), h, where)  # unit chords: only the stations and h are checked
        union = np.union1d(np.asarray(self.stations), np.asarray(xi))
        if union.size > MAX_STATIONS:
            raise ParameterError(f"{where('x_over_R', len(xi) - 1)}: the two tables have {union.size} stations "
                                 f"together, at most {MAX_STATIONS}")
        chords = np.interp(union, self.stations, self.chords)
        return Planform(self.span, tuple(float(v) for v in union), tuple(float(v) for v in chords),
                        tuple(float(v) for v in np.interp(union, xi, h)), self.spar)

    def with_thickness_csv(self, path) -> "Planform":
        """This planform with the thickness table of a CSV thickness file (columns ``x_over_R,thickness_m``, a
        header row; docs/wings.md), by :meth:`with_thickness`; a bad file is refused with its line and column."""
        from .io import read_csv_columns

        columns, lines = read_csv_columns(path, "thickness file", THICKNESS_CSV_COLUMNS)
        names = list(columns)
        return self.with_thickness(
            columns["x_over_R"], columns["thickness_m"],
            lambda column, i: (f"thickness file {str(path)!r}, line {lines[min(i, len(lines) - 1)]}, column "
                               f"{names.index(column) + 1 if column in names else '?'} ({column})"))

    def to_csv(self, path):
        """Write the table as a CSV planform file (exact floats; :meth:`from_csv` reads it back), atomically."""
        from .io import write_csv

        cols = {"x_over_R": list(self.stations), "chord_m": list(self.chords)}
        if self.thickness is not None:
            cols["thickness_m"] = list(self.thickness)
        return write_csv(path, cols, fmt=".17g")

    # ------------------------------------------------------------------------------------------------------------
    # the interpolant and its integrals
    # ------------------------------------------------------------------------------------------------------------
    def _x(self, x):
        import numpy as np

        x = np.asarray(x, dtype=float)
        tol = 1e-12 * self.span
        if x.size and (not np.all(np.isfinite(x)) or x.min() < -tol or x.max() > self.span + tol):
            raise ParameterError(f"Planform: stations must be in [0, R] = [0, {self.span:g}] m, got "
                                 f"[{x.min():g}, {x.max():g}]")
        return np.clip(x, 0.0, self.span)

    def chord_at(self, x):
        """The chord c(x) [m] at the stations x [m] from the root (array-like, in [0, R]), linear between the
        table's stations."""
        import numpy as np

        return np.interp(self._x(x) / self.span, self.stations, self.chords)

    def thickness_at(self, x, thickness: float | None = None):
        """The thickness h(x) [m] at the stations x [m]: the table's, linear between its stations, or the uniform
        ``thickness`` [m] (for a planform without a table; giving both is refused)."""
        import numpy as np

        h = self._uniform_thickness(thickness)
        x = self._x(x)
        if h is not None:
            return np.full(x.shape, h)
        return np.interp(x / self.span, self.stations, self.thickness)

    def _uniform_thickness(self, thickness):
        if thickness is None:
            if self.thickness is None:
                raise ParameterError("Planform: no thickness table; give a uniform thickness [m]")
            return None
        if self.thickness is not None:
            raise ParameterError(f"Planform: it has a thickness table; a uniform thickness ({thickness!r}) would "
                                 "contradict it (give one or the other)")
        return positive("Planform", "thickness", thickness)

    def quadrature(self, points: int = 4):
        """A composite Gauss-Legendre rule over the table's intervals: nodes x [m] and weights w [m] with
        sum w f(x) = int_0^R f dx exactly for f a polynomial of degree <= 2 points - 1 on each interval (the
        interpolated chord and thickness are linear there; a global rule would stumble over their kinks)."""
        import numpy as np

        n = integer("Planform.quadrature", "points", points, 1, 64)
        a, wa = np.polynomial.legendre.leggauss(n)
        x0 = np.asarray(self.stations[:-1]) * self.span
        dx = np.diff(np.asarray(self.stations)) * self.span
        x = (x0[:, None] + 0.5 * dx[:, None] * (a[None, :] + 1.0)).ravel()
        w = (0.5 * dx[:, None] * wa[None, :]).ravel()
        return x, w

    def chord_moment(self, k: int) -> float:
        """int_0^R c(x)^k dx [m^(k+1)] of the interpolated chord, exactly (Gauss with (k + 2) // 2 points per
        interval: c^k is a polynomial of degree k there); k = 1 is the area."""
        import numpy as np

        k = integer("Planform.chord_moment", "k", k, 0, 100)
        x, w = self.quadrature(max(1, (k + 2) // 2))
        return float(np.dot(w, self.chord_at(x) ** k))

    def area_moment(self, k: int) -> float:
        """int_0^R c(r) r^k dr [m^(k+2)], exactly (c r^k is a polynomial of degree k + 1 on each interval)."""
        import numpy as np

        k = integer("Planform.area_moment", "k", k, 0, 100)
        x, w = self.quadrature(max(1, (k + 3) // 2))
        return float(np.dot(w, self.chord_at(x) * x ** k))

    @property
    def area(self) -> float:
        """S = int_0^R c dr [m^2] (one wing)."""
        xi, c = self.stations, self.chords
        return self.span * sum(0.5 * (c[i] + c[i + 1]) * (xi[i + 1] - xi[i]) for i in range(len(xi) - 1))

    @property
    def aspect_ratio(self) -> float:
        """R^2 / S [-] of one wing (R/c for the rectangle, as WingParams.aspect_ratio)."""
        return self.span ** 2 / self.area

    @property
    def mean_thickness(self) -> float | None:
        """int_0^R c h dx / S [m], the chord-weighted mean of the thickness table (None without one): the uniform
        thickness of equal mass. Exact for the linear interpolants: int over [a, b] of c h = (b - a) (c_a h_a / 3
        + (c_a h_b + c_b h_a) / 6 + c_b h_b / 3)."""
        if self.thickness is None:
            return None
        xi, c, h = self.stations, self.chords, self.thickness
        ch = sum((xi[i + 1] - xi[i]) * (c[i] * h[i] / 3.0 + (c[i] * h[i + 1] + c[i + 1] * h[i]) / 6.0
                                        + c[i + 1] * h[i + 1] / 3.0) for i in range(len(xi) - 1))
        return self.span * ch / self.area

    @property
    def mean_chord(self) -> float:
        """S / R [m]."""
        return self.area / self.span

    def radius(self, k: int) -> float:
        """The non-dimensional radius of the k-th moment of area r_k [-]: r_k^k = int c r^k dr / (S R^k)."""
        k = integer("Planform.radius", "k", k, 1, 100)
        return (self.area_moment(k) / (self.area * self.span ** k)) ** (1.0 / k)

    @property
    def r1(self) -> float:
        """r_1 [-] (the centroid's radius over R)."""
        return self.radius(1)

    @property
    def r2(self) -> float:
        """r_2 [-] (1/sqrt(3) for the rectangle)."""
        return self.radius(2)

    @property
    def r3(self) -> float:
        """r_3 [-]."""
        return self.radius(3)

    def mass(self, density: float, thickness: float | None = None) -> float:
        """Wing mass [kg]: rho_w int_0^R c h dr [kg] of the plate of density ``density`` [kg/m^3] with the table's
        thickness or the uniform ``thickness`` [m] (one of the two), plus the spar's rho_s b_s t_s R if any (the
        spar counted on top of the plate)."""
        import numpy as np

        rho = positive("Planform.mass", "density", density)
        x, w = self.quadrature(2)  # c h is quadratic on each interval: 2 points are exact
        plate = rho * float(np.dot(w, self.chord_at(x) * self.thickness_at(x, thickness)))
        return plate + (0.0 if self.spar is None else self.spar.mass_per_length * self.span)

