out: results/admittance_bounds
virtual_mass:
- 50.0
- 12.0
- 10.0
