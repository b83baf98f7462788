"""Camera paths through a world: planning, keyframe spacing, headings with jitter, odometry noise."""

from topobench_sim.routes.plan import OdometryNoise, Route, RouteSpec, noisy_odometry, plan_route

__all__ = ["OdometryNoise", "Route", "RouteSpec", "noisy_odometry", "plan_route"]
