deflection: 2.0
duration: 3.0
latency: 0.005
out: results/stability_boundary/deflection_2deg
rigid: false
servo_frequency: 12.0
stiffness:
- 10000.0
- 30000.0
- 100000.0
- 300000.0
- 1000000.0
threshold: 0.1
