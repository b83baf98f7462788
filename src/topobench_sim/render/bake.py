"""Light baked into every vertex of a catalog world, once per world and condition: ambient
occlusion, the daylight that enters through the windows (sky and sun, with the shadows of
everything in the way) and the ceiling lights (each with its shadows), by ray casting (Embree,
through embreex) against the world's own geometry. Flat shading is the cheapest tell of CG; this is
what replaces it. The renderer then draws with pyrender's flat shader: texture × baked colour.

Units are relative: a vertex's light is ambient·AO + sky·(sky seen) + lamps + sun, then an exposure
and the display gamma (the flat shader multiplies sRGB texels, so the factor is light^(1/2.2))."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

import topobench_sim.exact as exact
from topobench_sim.world.conditions import Lighting
from topobench_sim.world.geometry import MeshBatch

AO_RADIUS = 0.4  # metres: occluders farther than this do not darken a point
AO_STRENGTH = 0.55  # how dark a fully enclosed point gets (1: black)
N_RAYS = 16  # hemisphere directions per vertex (a fixed cosine-weighted spiral)
N_LAMPS = 6  # nearest ceiling lights that light a vertex
LAMP_REACH = 9.0
EPS = 2e-3
K_LAMP, K_SUN, K_SKY, K_AMBIENT, K_BOUNCE = 1.15, 0.55, 0.9, 0.35, 0.22
EXPOSURE = 0.9
GAMMA = 1 / 2.2


@dataclass
class Terms:
    """Per vertex: ambient occlusion (share of hemisphere open within AO_RADIUS), sky seen (share
    of rays that leave the building), lamp irradiance and sun irradiance (with shadows)."""

    ao: np.ndarray
    sky: np.ndarray
    lamp: np.ndarray
    sun: np.ndarray


def _hemisphere(n: int) -> np.ndarray:
    """`n` cosine-weighted directions about +z (a Fibonacci spiral): the same for every vertex."""
    k = np.arange(n) + 0.5
    r = np.sqrt(k / n)
    phi = k * math.pi * (3 - math.sqrt(5))
    return np.stack([r * np.cos(phi), r * np.sin(phi), np.sqrt(1 - r * r)], axis=1)


def _frames(normals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A tangent frame (t, b) for every normal, chosen deterministically."""
    helper = np.where(np.abs(normals[:, 2:3]) < 0.9, np.array([[0.0, 0.0, 1.0]]), np.array([[1.0, 0.0, 0.0]]))
    t = np.cross(helper, normals)
    t /= np.maximum(np.linalg.norm(t, axis=1, keepdims=True), 1e-12)
    return t, np.cross(normals, t)


class RayScene:
    """Embree over a set of triangle batches (the occluders)."""

    def __init__(self, batches: list[MeshBatch]) -> None:
        from embreex import mesh_construction, rtcore_scene

        self.scene = rtcore_scene.EmbreeScene()
        pos = np.concatenate([b.positions for b in batches]).astype(np.float32)
        offsets = np.cumsum([0] + [len(b.positions) for b in batches[:-1]])
        faces = np.concatenate([b.faces + o for b, o in zip(batches, offsets)]).astype(np.int32)
        mesh_construction.TriangleMesh(self.scene, pos, faces)

    def distance(self, origins: np.ndarray, dirs: np.ndarray, chunk: int = 1 << 20) -> np.ndarray:
        """Distance to the first hit along each ray (inf where none)."""
        out = np.empty(len(origins), np.float32)
        for s in range(0, len(origins), chunk):
            d = self.scene.run(origins[s:s + chunk].astype(np.float32), dirs[s:s + chunk].astype(np.float32),
                               query="DISTANCE")
            out[s:s + chunk] = d
        out[out > 1e30] = np.inf
        return out

    def first_hit(self, origins: np.ndarray, dirs: np.ndarray, chunk: int = 1 << 20) -> tuple[np.ndarray, np.ndarray]:
        """Distance to the first hit along each ray (inf where none) and whether it hit a face from
        behind (the ray along the face's winding normal)."""
        dist = np.empty(len(origins), np.float32)
        back = np.zeros(len(origins), bool)
        for s in range(0, len(origins), chunk):
            d = dirs[s:s + chunk].astype(np.float32)
            r = self.scene.run(origins[s:s + chunk].astype(np.float32), d, output=1)
            hit = r["primID"] >= 0
            dist[s:s + chunk] = np.where(hit, r["tfar"], np.inf)
            back[s:s + chunk] = hit & (np.einsum("ij,ij->i", r["Ng"], d) > 0)
        return dist, back

    def occluded(self, origins: np.ndarray, dirs: np.ndarray, far: np.ndarray) -> np.ndarray:
        """Whether anything lies on each ray closer than `far`."""
        hit = self.scene.run(origins.astype(np.float32), dirs.astype(np.float32), dists=far.astype(np.float32),
                             query="OCCLUDED")
        return hit >= 0


def _hemisphere_hits(scene: RayScene, pos: np.ndarray, nor: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(n, N_RAYS) distances to the first hit over each vertex's hemisphere, and which hits were of
    a face from behind."""
    t, b = _frames(nor)
    h = _hemisphere(N_RAYS)
    dirs = (t[:, None, :] * h[None, :, 0:1] + b[:, None, :] * h[None, :, 1:2] + nor[:, None, :] * h[None, :, 2:3])
    origins = np.repeat(pos + nor * EPS, N_RAYS, axis=0)
    dist, back = scene.first_hit(origins, dirs.reshape(-1, 3))
    return dist.reshape(len(pos), N_RAYS), back.reshape(len(pos), N_RAYS)


def _ao_sky(scene: RayScene, pos: np.ndarray, nor: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Openness within AO_RADIUS, the share of rays that leave the building, and the normals
    corrected where a model's faces are wound inside out: nearly every ray meets a face from
    behind, so the vertex looks into its own solid and faces the other way."""
    dist, back = _hemisphere_hits(scene, pos, nor)
    inside = back.mean(axis=1) >= 0.9
    if inside.any():
        nor = nor.copy()
        nor[inside] = -nor[inside]
        dist[inside] = _hemisphere_hits(scene, pos[inside], nor[inside])[0]
    open_ = (dist > AO_RADIUS).mean(axis=1)
    return 1.0 - AO_STRENGTH * (1.0 - open_), np.isinf(dist).mean(axis=1), nor


def _lamps(scene: RayScene, pos: np.ndarray, nor: np.ndarray, lamps: np.ndarray) -> np.ndarray:
    if not len(lamps):
        return np.zeros(len(pos))
    from scipy.spatial import cKDTree

    k = min(N_LAMPS, len(lamps))
    dist, idx = cKDTree(lamps).query(pos, k=k, distance_upper_bound=LAMP_REACH)
    dist, idx = dist.reshape(len(pos), k), idx.reshape(len(pos), k)
    ok = np.isfinite(dist)
    idx = np.where(ok, idx, 0)
    vec = lamps[idx] - pos[:, None, :]
    d = np.maximum(np.linalg.norm(vec, axis=2), 1e-6)
    ldir = vec / d[..., None]
    cos_s = np.clip(np.einsum("nkj,nj->nk", ldir, nor), 0.0, None)
    lobe = 0.25 + 0.75 * np.clip(ldir[..., 2], 0.0, None)  # a ceiling light shines mostly down
    contrib = np.where(ok, lobe * cos_s / (d * d + 0.25), 0.0)
    live = contrib > 1e-4
    origins = (pos[:, None, :] + nor[:, None, :] * EPS).repeat(k, axis=1)[live]
    blocked = scene.occluded(origins, ldir[live], d[live] - 0.06)
    contrib[live] *= ~blocked
    return contrib.sum(axis=1)


def _sun(scene: RayScene, pos: np.ndarray, nor: np.ndarray, light: Lighting) -> np.ndarray:
    if light.sun_intensity <= 0:
        return np.zeros(len(pos))
    az, el = math.radians(light.sun_azimuth_deg), math.radians(light.sun_elevation_deg)
    s = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
    cos_s = np.clip(exact.matmul(nor, s), 0.0, None)
    live = cos_s > 0
    out = np.zeros(len(pos))
    hits = scene.distance((pos + nor * EPS)[live], np.broadcast_to(s, (int(live.sum()), 3)))
    out[live] = cos_s[live] * np.isinf(hits)
    return out


def bake_terms(receivers: dict[str, MeshBatch], occluders: list[MeshBatch], lamps: np.ndarray,
               light: Lighting) -> dict[str, Terms]:
    """The light terms of every vertex of `receivers`, cast against `occluders`."""
    scene = RayScene(occluders)
    names = list(receivers)
    pos = np.concatenate([receivers[n].positions for n in names]).astype(np.float64)
    nor = np.concatenate([receivers[n].normals for n in names]).astype(np.float64)
    nor /= np.maximum(np.linalg.norm(nor, axis=1, keepdims=True), 1e-12)
    ao, sky, nor = _ao_sky(scene, pos, nor)
    lamp = _lamps(scene, pos, nor, np.asarray(lamps, float).reshape(-1, 3))
    sun = _sun(scene, pos, nor, light)
    out, at = {}, 0
    for n in names:
        k = len(receivers[n].positions)
        out[n] = Terms(ao[at:at + k], sky[at:at + k], lamp[at:at + k], sun[at:at + k])
        at += k
    return out


def _to_colour(light_rgb: np.ndarray, exposure: float) -> np.ndarray:
    """Linear light → the flat shader's multiplier of sRGB texels (alpha 1)."""
    c = np.power(np.clip(light_rgb * exposure, 0.0, None), GAMMA)
    return np.concatenate([c, np.ones((len(c), 1))], axis=1).astype(np.float32)


def vertex_colours(terms: dict[str, Terms], light: Lighting, lamp_scale: float = 1.0,
                   exposure: float = EXPOSURE) -> dict[str, np.ndarray]:
    """The baked colour of every vertex under a lighting: ambient (sky light and light bounced off
    the room, both blocked where the hemisphere is occluded), light through windows, lamps (the
    building's own at every time of day, scaled by `lamp_scale`: a condition's intensity; 0 is
    lamps off), sun. The preset's ambient and sun are what comes in from outside; at night they are
    faint and the room is lit by its lamps."""
    k_lamp = K_LAMP * lamp_scale
    lamp_rgb = np.array(light.lamp_colour) * k_lamp
    sun_rgb = np.array(light.sun_colour) * light.sun_intensity * K_SUN
    sky_rgb = np.array(light.sun_colour) * light.sun_intensity * K_SKY * 0.35 + np.array(light.ambient) * K_SKY
    every = [t for t in terms.values()]
    mean_direct = float(np.mean(np.concatenate([t.lamp for t in every]))) * k_lamp if every else 0.0
    ambient = np.array(light.ambient) * K_AMBIENT + K_BOUNCE * mean_direct * np.array(light.lamp_colour)
    out = {}
    for name, t in terms.items():
        rgb = (t.ao[:, None] * ambient + t.sky[:, None] * sky_rgb + t.lamp[:, None] * lamp_rgb
               + t.sun[:, None] * sun_rgb)
        out[name] = _to_colour(rgb, exposure)
    return out


def emissive_colours(batches: dict[str, MeshBatch], rgb) -> dict[str, np.ndarray]:
    """A constant colour for every vertex (glowing light fittings, the sky outside)."""
    c = np.concatenate([np.asarray(rgb, float), [1.0]]).astype(np.float32)
    return {n: np.tile(c, (len(b.positions), 1)) for n, b in batches.items()}


def outdoor_colours(batches: dict[str, MeshBatch], light: Lighting, exposure: float = EXPOSURE) -> dict[str, np.ndarray]:
    """Sky and ground as the hour's daylight shows them (no shadows outside: nothing stands there;
    at night the outdoors is all but dark)."""
    el = math.radians(light.sun_elevation_deg)
    sky = np.array(light.sun_colour) * light.sun_intensity * 0.75 + np.array(light.ambient) * 0.8
    ground = np.array(light.sun_colour) * light.sun_intensity * K_SUN * max(math.sin(el), 0.0) + sky * 0.3
    out = {}
    for n, b in batches.items():
        rgb = sky if n == "sky" else ground
        out[n] = _to_colour(np.tile(rgb, (len(b.positions), 1)), exposure)
    return out
