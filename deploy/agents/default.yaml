# A lattice-planner policy that drives cleanly: theta in the paper's order
# [gamma, w_mc, w_al, w_hys, w_do, w_co, w_v1, w_v2]; gamma in [0.6, 1], weights in [1, 10].
gamma: 1.0
w_mc: 3.0
w_al: 3.0
w_hys: 5.0
w_do: 5.0
w_co: 5.0
w_v1: 10.0
w_v2: 2.0
