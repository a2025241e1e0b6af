return: -24.22647553176729
E_tot: 32.502245943393895
safety_stop: 0.0
holes_drilled: 3.0
operators:
- 985062
- 926978
- 907524
- 981327
- 950362
- 972949
- 955991
- 981585
- 939414
- 903358
- 984657
- 986317
base:
  return: -15.200795202024985
  E_tot: 27.49865317499957
  safety_stop: 0.0
  holes_drilled: 3.0
  operators:
  - 985062
  - 926978
  - 907524
  - 981327
  - 950362
  - 972949
  - 955991
  - 981585
  - 939414
  - 903358
  - 984657
  - 986317
  source: results/tuned_damping/schedule.json
