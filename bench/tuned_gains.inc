// 24 fuzzy PID gains, block-major (Ke, Kd, alpha, beta) x blocks (x,L) (x,R) (y,L) (y,R) (theta,L) (theta,R).
// Best point (rounded to 6 decimals) of fpid_core.optimize.firefly(PopulationCost(infinity()), default bounds,
// n=20, generations=100, seed=1): infinity cost (MSE x + y + theta, paper window) 3.2e-3, star 1.2e-2.
// Read by bench_rollout.cpp (#include) and by compare_tuning.py, so every benchmark runs the same controller.
2.392448, 0.480639, -1.731356, -2.114245, 2.494619, 0.307783, -2.408368, -2.939868,
2.335391, 0.623507, -0.516418, -0.447639, 2.073913, 0.293495, -0.149361, -0.021615,
2.612831, 0.49455, -1.699817, -1.411655, 2.037994, 0.498612, -0.045529, -1.314736
