"""Routes through a world: waypoints to smooth keyframe paths, relative steps and odometry noise."""

from topobench_sim.records import OdometryNoise
from topobench_sim.routes.plan import (OdometryBias, Route, RouteSpec, noisy_step, plan_route, relative_step,
                                      traversal_bias)

__all__ = ["OdometryBias", "OdometryNoise", "Route", "RouteSpec", "noisy_step", "plan_route", "relative_step",
           "traversal_bias"]
