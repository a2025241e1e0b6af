axis: z
boundary_damping:
- 30.0
- 60.0
- 120.0
boundary_mass:
- 5.0
- 12.0
- 50.0
damping:
- 30.0
- 300.0
- 3000.0
damping_ratio: 0.3
deflection: 0.5
duration: 3.0
grasp_stiffness:
- 150.0
- 400.0
- 1000.0
- 1600.0
- 2500.0
- 4000.0
hand_mass: 1.5
out: results/coupled_stability
rigid: false
threshold: 0.1
