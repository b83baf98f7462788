"""Tables and plots of results (formatting only; figures come from `topobench_sim.scoring`)."""
