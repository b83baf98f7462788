# The paper's six baselines with the reference release's settings (docs/baselines.md).
# Thresholds are swept over each mapper's score range (101 values); the operating points L_A.O.@90,
# L_A.O.@99 and BLA_max are chosen on the validation cases. The release's tuned thresholds, for
# comparison: GM τ = 0.5 (BLA_max) / 0.65 (L_A.O.@90); SM-Med 0.5 / 0.6; SM-All 0.45 / 0.6; PBU 0.3 / 0.65.
name: topobench
grid: 101
# The learned baselines' descriptors: not the model that typed the split (DESIGN §3; docs/vpr.md says
# why VLAD over block 7 maps what VLAD over block 6 typed). "reference" runs them on the typing model.
model: dinov2s-b7-vlad
mappers:
  gm: {}
  sm-med: {h: 9}
  sm-all: {h: 9}
  pbu: {alpha: 1.0, beta: 1.0e-6, w_u: 7, kappa: 15.0, eta: 0.3, s_new: 0.22, p_leave: 0.01, p_return: 0.1}
  fabmap: {p_z_e: 0.39, p_z_not_e: 0.005, p_new: 0.9, motion: [0.05, 0.1, 0.3, 0.4, 0.1, 0.05]}
  ratslam: {size_xy: 11, size_th: 36, cell_m: 0.5}
