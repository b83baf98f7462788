"""Optional habitat-sim backend: renders the world's exported `.glb` when habitat-sim is installed.

habitat-sim ships through conda only, so this backend is import-gated: asking for it without
habitat-sim installed is one clear error, never a crash at import time.
"""

from __future__ import annotations

import math
import tempfile
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from topobench_sim.errors import InputError
from topobench_sim.render.base import CameraModel


def habitat_simulator(glb: Path, width: int, height: int, hfov_deg: float):
    """A habitat-sim simulator on `glb` with one RGB sensor at the agent's origin; (sim, habitat_sim)."""
    try:
        import habitat_sim
    except ImportError:
        raise InputError("habitat", "habitat-sim is not installed",
                         "install it with conda (conda install habitat-sim -c aihabitat) or use --renderer pyrender") from None
    sim_cfg = habitat_sim.SimulatorConfiguration()
    sim_cfg.scene_id = str(glb)
    sensor = habitat_sim.CameraSensorSpec()
    sensor.uuid = "rgb"
    sensor.sensor_type = habitat_sim.SensorType.COLOR
    sensor.resolution = [height, width]
    sensor.position = [0.0, 0.0, 0.0]  # the agent state is the camera pose
    sensor.hfov = hfov_deg
    agent = habitat_sim.agent.AgentConfiguration(sensor_specifications=[sensor])
    return habitat_sim.Simulator(habitat_sim.Configuration(sim_cfg, [agent])), habitat_sim


def render_habitat(sim, habitat_sim, positions: np.ndarray, rotations_xyzw: np.ndarray) -> Iterator[np.ndarray]:
    """RGB uint8 images at camera poses given in habitat's own frame (y up, −z forward)."""
    from habitat_sim.utils.common import quat_from_coeffs

    agent = sim.get_agent(0)
    for p, q in zip(np.asarray(positions, float), np.asarray(rotations_xyzw, float)):
        state = habitat_sim.AgentState()
        state.position = p
        state.rotation = quat_from_coeffs(q)
        agent.set_state(state)
        yield np.ascontiguousarray(sim.get_sensor_observations()["rgb"][:, :, :3])


class HabitatRenderer:
    """Renders poses through habitat-sim's simulator on the world exported as glTF binary."""

    name = "habitat"

    def __init__(self, world, condition, camera: CameraModel) -> None:
        from topobench_sim.world.export import export_glb

        self._tmp = tempfile.TemporaryDirectory()
        glb = Path(self._tmp.name) / "world.glb"
        export_glb(world, glb, condition)
        hfov = math.degrees(2 * math.atan(camera.intrinsics.width / (2 * camera.intrinsics.fx)))
        self.sim, self.habitat_sim = habitat_simulator(glb, camera.intrinsics.width, camera.intrinsics.height, hfov)

    def render(self, poses: np.ndarray) -> list[np.ndarray]:
        """RGB uint8 images; a z-up pose (x, y, z, yaw[, pitch]) is habitat position (x, z, −y) and
        rotation `habitat_rotations`."""
        poses = np.asarray(poses, float)
        positions = np.stack([poses[:, 0], poses[:, 2], -poses[:, 1]], axis=1)
        pitch = poses[:, 4] if poses.shape[1] > 4 else np.zeros(len(poses))
        return list(render_habitat(self.sim, self.habitat_sim, positions, habitat_rotations(poses[:, 3], pitch)))


def habitat_rotations(yaw: np.ndarray, pitch: np.ndarray) -> np.ndarray:
    """(n, 4) habitat camera rotations (x, y, z, w) of z-up headings and pitches (rad, positive up):
    yaw − π/2 about habitat's +y (up), then the pitch about the camera's own +x (right), which turns
    its −z view axis up."""
    half = (np.asarray(yaw, float) - math.pi / 2) / 2
    tilt = np.asarray(pitch, float) / 2
    cy, sy, cp, sp = np.cos(half), np.sin(half), np.cos(tilt), np.sin(tilt)
    return np.stack([cy * sp, sy * cp, -sy * sp, cy * cp], axis=1)  # (0, sy, 0, cy) ⊗ (sp, 0, 0, cp)

