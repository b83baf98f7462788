"""Optional habitat-sim backend: renders the world's exported `.glb` when habitat-sim is installed.

habitat-sim ships through conda only, so this backend is import-gated: asking for it without
habitat-sim installed is one clear error, never a crash at import time.
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np

from topobench_sim.errors import InputError
from topobench_sim.render.base import CameraModel


class HabitatRenderer:
    """Renders poses through habitat-sim's simulator on the world exported as glTF binary."""

    name = "habitat"

    def __init__(self, world, condition, camera: CameraModel) -> None:
        try:
            import habitat_sim
        except ImportError:
            raise InputError("habitat", "habitat-sim is not installed",
                             "install it with conda (conda install habitat-sim -c aihabitat) or use --renderer pyrender") from None
        from topobench_sim.world.export import export_glb

        self._tmp = tempfile.TemporaryDirectory()
        glb = Path(self._tmp.name) / "world.glb"
        export_glb(world, glb, condition)
        sim_cfg = habitat_sim.SimulatorConfiguration()
        sim_cfg.scene_id = str(glb)
        sensor = habitat_sim.CameraSensorSpec()
        sensor.uuid = "rgb"
        sensor.sensor_type = habitat_sim.SensorType.COLOR
        sensor.resolution = [camera.intrinsics.height, camera.intrinsics.width]
        sensor.hfov = math.degrees(2 * math.atan(camera.intrinsics.width / (2 * camera.intrinsics.fx)))
        agent = habitat_sim.agent.AgentConfiguration(sensor_specifications=[sensor])
        self.sim = habitat_sim.Simulator(habitat_sim.Configuration(sim_cfg, [agent]))
        self.habitat_sim = habitat_sim

    def render(self, poses: np.ndarray) -> list[np.ndarray]:
        """RGB uint8 images; habitat is y-up, so a z-up pose (x, y, z, yaw) maps to (x, z, −y)."""
        import quaternion  # numpy-quaternion comes with habitat-sim

        out = []
        agent = self.sim.get_agent(0)
        for x, y, z, yaw in np.asarray(poses, float):
            state = self.habitat_sim.AgentState()
            state.position = np.array([x, z - 1.5, -y])  # sensor sits 1.5 m above the agent base by default
            state.rotation = quaternion.from_rotation_vector([0.0, yaw - math.pi / 2, 0.0])
            agent.set_state(state)
            out.append(np.ascontiguousarray(self.sim.get_sensor_observations()["rgb"][:, :, :3]))
        return out
