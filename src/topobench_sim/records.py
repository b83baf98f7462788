"""The records every stage exchanges (DESIGN §2): frames, traversals, cases, splits.

Plain frozen dataclasses with no I/O; reading and writing them lives in `topobench_sim.io`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

CASE_TYPES: tuple[str, ...] = ("A+P", "P.O.", "A.O.")
REVISIT_TYPES: frozenset[str] = frozenset({"A+P", "P.O."})
VARIANTS: tuple[str, ...] = ("loop", "kidnapped")
ROLES: tuple[str, ...] = ("val", "test")

TRAVERSAL_SCHEMA = 1
SPLIT_SCHEMA = 3
SPLIT_SCHEMAS: tuple[int, ...] = (2, 3)  # what readers accept: schema 2 is schema 3 without `factors`
RESULTS_SCHEMA = 1
NOVEL_TYPES: frozenset[str] = frozenset({"A.O."})


@dataclass(frozen=True)
class Frame:
    """One keyframe of a traversal: time, image path (relative to the traversal), pose, travelled distance."""

    index: int
    t: float
    image: str
    x: float
    y: float
    z: float
    yaw: float
    s: float


@dataclass(frozen=True)
class Intrinsics:
    """Pinhole camera intrinsics in pixels."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float


@dataclass(frozen=True)
class TraversalMeta:
    """What a traversal is: where, under which condition, from which source and licence; `camera`, for
    rendered traversals, the camera model that made the images (lens and effects, as
    `CameraPipeline.describe()` gives them), None where there is none to tell (meta.json omits it)."""

    env: str
    condition: str
    intrinsics: Intrinsics
    source: str
    licence: str
    schema_version: int = TRAVERSAL_SCHEMA
    camera: dict | None = None
    attribution: tuple[dict, ...] = ()  # the assets the images show (library, id, name, creator, licence)


@dataclass(frozen=True)
class Traversal:
    """A named sequence of frames through one environment."""

    name: str
    meta: TraversalMeta
    frames: tuple[Frame, ...]


@dataclass(frozen=True)
class SeqRef:
    """A subsequence of one traversal: row indices into its frames.csv."""

    traversal: str
    frames: tuple[int, ...]


@dataclass(frozen=True)
class ViewpointGap:
    """How far a case's test views stand from the map's views of the same places: medians over its test
    keyframes of the lateral offset (m) and |yaw difference| (°) to the nearest mapping keyframe of
    their ground truth."""

    lateral_m: float
    yaw_deg: float


@dataclass(frozen=True)
class Factors:
    """Why a case is hard, measured from its poses and the typing model's descriptors (docs/protocol.md,
    "Why is a case hard?"): how many test keyframes back from the end the window stays of its aliased
    type, the viewpoint gap to the map (None without ground truth in the map, as for A.O.), the test's
    keyframe spacing over the map's (None where undefined), and the (map, test) conditions."""

    aliased_extent: int
    viewpoint_gap: ViewpointGap | None
    spacing_ratio: float | None
    condition_pair: tuple[str, str]


# The numeric factors a case can be binned by (`transfer --bin-by`, the report) instead of its measured
# AMBIGUITY (r, S⁻): Factors' fields, viewpoint_gap's two parts by their own names; and every factor drawn.
AMBIGUITY = "ambiguity"
NUMERIC_FACTORS: tuple[str, ...] = ("aliased_extent", "lateral_m", "yaw_deg", "spacing_ratio")
FACTORS: tuple[str, ...] = NUMERIC_FACTORS + ("condition_pair",)


@dataclass(frozen=True)
class Case:
    """One benchmark case (one line of cases.jsonl). Map index k is the k-th keyframe of map + intermediate."""

    id: str
    env: str
    type: str
    variant: str
    role: str
    map: SeqRef
    intermediate: SeqRef
    test: SeqRef
    gt: tuple[tuple[int, ...], ...]
    route_to_gt: tuple[float, ...]
    s_plus: float | None
    s_minus: float | None
    ratio: float | None
    distractor: int | None
    factors: Factors | None = None  # None in a schema-2 split, which predates them

    @property
    def n_map(self) -> int:
        """Number of map indices the mapper can answer with (map followed by intermediate)."""
        return len(self.map.frames) + len(self.intermediate.frames)

    @property
    def is_revisit(self) -> bool:
        """True when the last test keyframe shows a mapped place."""
        return self.type in REVISIT_TYPES

    @property
    def n_mapping(self) -> int:
        """Number of mapping keyframes (map indices below it); intermediate keyframes follow."""
        return len(self.map.frames)


@dataclass(frozen=True)
class MeasureParams:
    """The constants that measure and type a window (DESIGN §3), stated once, with the reference release's defaults.

    `L` test keyframes per window; `la` keyframes of sequence similarity; `alpha` the A+P ratio; `tau_a`
    the A.O. distractor score; `t2` the similarity that makes a revisit recognisable; `halo` (m) both the
    distractor halo and the novelty distance; ground truth within `gt_radius` (m) and `gt_heading_deg`.
    """

    L: int = 10
    la: int = 2
    alpha: float = 0.9
    tau_a: float = 0.35
    t2: float = 0.35
    halo: float = 3.0
    gt_radius: float = 1.5
    gt_heading_deg: float = 90.0


@dataclass(frozen=True)
class OdometryNoise:
    """The split's odometry model. White noise, drawn per step from a seed of the split, the traversal
    and the rows: σ of translation = trans·|step| + trans_floor (m) per axis, σ of yaw = rot·|Δyaw| +
    rot_floor (rad). Drift, drawn once per traversal from the split's seed and the traversal's name and
    applied to every step of it (UMBmark's systematic errors): a distance scale error of σ `scale`
    (mean wheel radius), a turn scale error of σ `turn_scale` (wheelbase) and a yaw bias of σ
    `yaw_per_m` rad per metre travelled (unequal wheel diameters). The drift defaults give the RMS
    return error of an uncalibrated robot on UMBmark's 4 m square, 2% of the 16 m driven (docs/protocol.md);
    a split.json without them was made without drift, and reads as zero drift."""

    trans: float = 0.03
    trans_floor: float = 0.005
    rot: float = 0.05
    rot_floor: float = 0.005
    scale: float = 0.02
    turn_scale: float = 0.0126
    yaw_per_m: float = 0.00495


NO_DRIFT = {"scale": 0.0, "turn_scale": 0.0, "yaw_per_m": 0.0}


@dataclass(frozen=True)
class SplitParams:
    """The parameters a split fixes (DESIGN §3): its reference (typing) model, seed, measurement
    constants, success radius `d`, validation share and odometry noise."""

    name: str
    model: str
    seed: int
    measure: MeasureParams = MeasureParams()
    d: float = 3.0
    val_share: float = 0.2
    odometry: OdometryNoise = OdometryNoise()
    schema_version: int = SPLIT_SCHEMA


@dataclass(frozen=True)
class Split:
    """A set of cases with the parameters they were made under."""

    params: SplitParams
    cases: tuple[Case, ...]
    recipe: dict = field(default_factory=dict)
