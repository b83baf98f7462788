"""Routes through a world: waypoints to smooth keyframe paths, relative steps and odometry noise."""

from topobench_sim.records import OdometryNoise
from topobench_sim.routes.plan import Route, RouteSpec, noisy_step, plan_route, relative_step

__all__ = ["OdometryNoise", "Route", "RouteSpec", "noisy_step", "plan_route", "relative_step"]
